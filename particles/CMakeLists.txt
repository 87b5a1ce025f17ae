# The event-driven particle engine; builds and tests without PETSc.
add_library(zerog_particles src/engine.cpp src/fields.cpp src/run.cpp)
target_include_directories(zerog_particles PUBLIC include)
target_link_libraries(zerog_particles PUBLIC zerog_core PRIVATE fmt::fmt)
