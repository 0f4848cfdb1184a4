"""numpy twins of the numba kernels, the spec in code.

Each twin has the signature and the in-place outputs of the kernel it stands
for, and gives identical results; it is used while the kernels are not
compiled yet (and for small inputs, where importing numba costs more than it
saves). Nothing here imports numba.
"""
