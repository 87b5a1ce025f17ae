# The particle engine (filled in by the particle-engine work); builds without PETSc.
