"""numpy twins of the numba kernels, the spec in code.

Each module here computes what a kernel module computes, with the same
arguments and results, as vectorised numpy: readable, and usable before the
kernels are compiled (a fresh install) or where a frame is too small to be
worth importing numba. The kernels stay the fast path; tests compare the two.
"""
