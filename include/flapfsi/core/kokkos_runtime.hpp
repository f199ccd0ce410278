// Kokkos runtime guard for library users and tests: initialises Kokkos once
// per process if nobody has, reports the backend, and finalises only what it
// initialised. Safe to use when the application already initialised Kokkos.
#pragma once

#include <string>

namespace flapfsi {

struct KokkosRuntimeInfo {
  std::string kokkos_version;   ///< e.g. "3.4.1"
  std::string backend;          ///< default execution space, e.g. "OpenMP"
  std::string host_backend;     ///< default host execution space
  int concurrency = 0;          ///< threads (or device concurrency) of the default space
  bool initialized_by_flapfsi = false;
};

struct KokkosRuntimeOptions {
  /// Threads for host backends; -1 leaves it to Kokkos (OMP_NUM_THREADS).
  int num_threads = -1;
};

class KokkosRuntime {
 public:
  using Options = KokkosRuntimeOptions;

  /// Initialises Kokkos unless it already is. Several guards may coexist;
  /// the runtime is finalised when the last guard that flapfsi created goes,
  /// and only if flapfsi initialised it. Throws Error if Kokkos was already
  /// finalised in this process (Kokkos cannot be initialised twice).
  KokkosRuntime();
  explicit KokkosRuntime(const Options& options);
  ~KokkosRuntime();
  KokkosRuntime(const KokkosRuntime&) = delete;
  KokkosRuntime& operator=(const KokkosRuntime&) = delete;

  /// Like a guard that lives until the process exits (finalises via atexit
  /// if flapfsi initialised Kokkos). For bindings and simple programs.
  static void ensure_initialized(const Options& options = {});

  /// True while Kokkos is initialised (by anyone).
  static bool is_initialized();

  /// Backend and thread count; throws Error when Kokkos is not initialised.
  static KokkosRuntimeInfo info();

  /// One-line description, e.g. "Kokkos 3.4.1, backend OpenMP, 2 threads".
  static std::string describe();
};

}  // namespace flapfsi
