# The event-driven particle engine; builds and tests without PETSc.
add_library(zerog_particles src/engine.cpp src/cell_cost.cpp src/fields.cpp src/run.cpp src/checkpoint.cpp)
target_include_directories(zerog_particles PUBLIC include)
target_link_libraries(zerog_particles PUBLIC zerog_core PRIVATE fmt::fmt)
# The pair-prediction kernel vectorises only without errno from sqrt and FP-trap semantics
# (its selects must be if-converted); without contraction
# into fused multiply-adds its AVX-512, AVX2 and baseline clones round alike, so a seed
# gives the same run on any x86-64 machine.
# The cost model is compiled alike, so that it chooses the same grids as it did inside engine.cpp.
set_source_files_properties(src/engine.cpp src/cell_cost.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
