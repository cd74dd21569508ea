add_executable(motionkit main.cpp cli.cpp console.cpp stages.cpp import.cpp info.cpp generate.cpp denoise.cpp segment.cpp fit.cpp invariants.cpp fitts.cpp run.cpp mpi.cpp export.cpp report.cpp regenerate.cpp summary.cpp)
target_compile_options(motionkit PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(motionkit PRIVATE motionkit::analysis motionkit::datasets motionkit::report Boost::program_options
  glog::glog)
# MPI (Debian libopenmpi-dev): motionkit run under mpirun shards by rank and merges on rank 0
# (tools/mpi.hpp). Without it, such a launch is refused with the way round it.
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(motionkit PRIVATE MPI::MPI_C)
  target_compile_definitions(motionkit PRIVATE MOTIONKIT_HAVE_MPI)
  message(STATUS "motionkit: MPI found (${MPI_C_LIBRARIES}): mpirun -n N motionkit run shards by rank")
else()
  message(STATUS "motionkit: MPI not found: motionkit run under mpirun is refused (apt-get install libopenmpi-dev)")
endif()
