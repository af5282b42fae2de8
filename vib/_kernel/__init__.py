"""The native stepping kernel's C source (vib_kernel.c, vk_fmi.h) and its compiler driver (build.py)."""
