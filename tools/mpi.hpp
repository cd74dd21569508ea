#pragma once
// motionkit run under mpirun (docs/scale-out.md): each rank computes shard rank + 1 of size,
// rank 0 merges the shards once every rank is done. Built with MPI when CMake finds it
// (MOTIONKIT_HAVE_MPI); without it, a launch by mpirun is refused with the way round it.

#include <optional>

namespace motionkit::cli {

struct MpiLaunch {
  int rank = 0;  // 0 … size − 1
  int size = 1;  // > 1
};

// The launch when this process is one of several started by mpirun (OMPI_COMM_WORLD_SIZE or
// PMI_SIZE above 1 in the environment): MPI initialised (finalised at exit). nullopt for a
// process started alone. Throws OptionError when started by mpirun and built without MPI.
std::optional<MpiLaunch> mpi_launch();

// Whether every rank passed `ok` = true (a collective call: every rank must make it).
bool mpi_all(bool ok);
// The largest `value` any rank passed (collective).
int mpi_max(int value);

// Whether MPI support is built in.
bool mpi_built();

}  // namespace motionkit::cli
