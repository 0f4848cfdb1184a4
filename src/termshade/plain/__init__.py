"""Readable numpy twins of the numba kernels, used while those are not compiled yet.

Each module here gives the same results as the kernel it is named after and
imports only numpy and the parts of termshade that do not need numba.
"""
