"""numpy twins of the numba kernels, the spec in code."""
