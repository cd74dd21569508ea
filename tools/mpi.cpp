#include "mpi.hpp"

#include <cstdlib>
#include <cstring>
#include <string>

#include "motionkit/core/error.hpp"

#ifdef MOTIONKIT_HAVE_MPI
// The C API only (OpenMPI's mpi.h otherwise pulls in the deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace motionkit::cli {

namespace {

// The size of the launch the environment describes, or 0.
long launch_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name)) {
      char* end = nullptr;
      const long n = std::strtol(v, &end, 10);
      if (end != v && *end == '\0' && n > 0) return n;
    }
  }
  return 0;
}

#ifdef MOTIONKIT_HAVE_MPI
void finalize() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}
#endif

}  // namespace

bool mpi_built() {
#ifdef MOTIONKIT_HAVE_MPI
  return true;
#else
  return false;
#endif
}

std::optional<MpiLaunch> mpi_launch() {
  if (launch_size() <= 1) return std::nullopt;
#ifdef MOTIONKIT_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw Error("MPI_Init failed");
    std::atexit(finalize);
  }
  MpiLaunch launch;
  MPI_Comm_rank(MPI_COMM_WORLD, &launch.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &launch.size);
  if (launch.size <= 1) return std::nullopt;
  return launch;
#else
  throw OptionError("started by mpirun (" + std::to_string(launch_size()) +
                    " processes), but this motionkit is built without MPI (libopenmpi-dev was not found): run one "
                    "process per shard with --shard K/N (or --shard auto), then motionkit merge OUT.h5 SHARD...");
#endif
}

bool mpi_all(bool ok) {
#ifdef MOTIONKIT_HAVE_MPI
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return all != 0;
#else
  return ok;
#endif
}

int mpi_max(int value) {
#ifdef MOTIONKIT_HAVE_MPI
  int all = value;
  MPI_Allreduce(&value, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return all;
#else
  return value;
#endif
}

}  // namespace motionkit::cli
