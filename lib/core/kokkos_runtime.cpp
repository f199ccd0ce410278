// Kokkos runtime guard: initialise once, finalise only what flapfsi started.
#include "flapfsi/core/kokkos_runtime.hpp"

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/log.hpp"

#include <Kokkos_Core.hpp>

#include <cstdlib>
#include <mutex>

namespace flapfsi {
namespace {

struct RuntimeState {
  std::mutex mutex;
  int live_guards = 0;
  bool initialized_by_us = false;
  bool finalized_by_us = false;
  bool keep_until_exit = false;
  bool atexit_registered = false;
};

RuntimeState& state() {
  static RuntimeState s;
  return s;
}

void finalize_at_exit() {
  RuntimeState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.initialized_by_us && !s.finalized_by_us && Kokkos::is_initialized()) {
    Kokkos::finalize();
    s.finalized_by_us = true;
  }
}

// Requires s.mutex held.
void initialize_locked(RuntimeState& s, const KokkosRuntime::Options& options) {
  FLAPFSI_CHECK(options.num_threads == -1 || options.num_threads >= 1, ConfigError,
                "KokkosRuntime::Options::num_threads must be -1 (Kokkos default) or >= 1; got {}",
                options.num_threads);
  if (Kokkos::is_initialized()) return;
  FLAPFSI_CHECK(!s.finalized_by_us, Error,
                "Kokkos was finalised earlier in this process and cannot be initialised again; "
                "keep one flapfsi::KokkosRuntime alive for the whole program (or call "
                "KokkosRuntime::ensure_initialized() once)");
#if KOKKOS_VERSION >= 30700
  FLAPFSI_CHECK(!Kokkos::is_finalized(), Error,
                "Kokkos was finalised earlier in this process and cannot be initialised again; "
                "initialise it once for the whole program");
#endif
#if KOKKOS_VERSION >= 40000
  Kokkos::InitializationSettings settings;
  if (options.num_threads > 0) settings.set_num_threads(options.num_threads);
  Kokkos::initialize(settings);
#else
  Kokkos::InitArguments args;
  args.num_threads = options.num_threads;
  Kokkos::initialize(args);
#endif
  s.initialized_by_us = true;
  log::debug("initialised {}", KokkosRuntime::describe());
}

}  // namespace

KokkosRuntime::KokkosRuntime() : KokkosRuntime(Options{}) {}

KokkosRuntime::KokkosRuntime(const Options& options) {
  RuntimeState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  initialize_locked(s, options);
  ++s.live_guards;
}

KokkosRuntime::~KokkosRuntime() {
  RuntimeState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  --s.live_guards;
  if (s.live_guards == 0 && s.initialized_by_us && !s.keep_until_exit &&
      Kokkos::is_initialized()) {
    Kokkos::finalize();
    s.finalized_by_us = true;
  }
}

void KokkosRuntime::ensure_initialized(const Options& options) {
  RuntimeState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  initialize_locked(s, options);
  if (s.initialized_by_us) {
    s.keep_until_exit = true;
    if (!s.atexit_registered) {
      std::atexit(finalize_at_exit);
      s.atexit_registered = true;
    }
  }
}

bool KokkosRuntime::is_initialized() { return Kokkos::is_initialized(); }

KokkosRuntimeInfo KokkosRuntime::info() {
  FLAPFSI_CHECK(Kokkos::is_initialized(), Error,
                "Kokkos is not initialised; create a flapfsi::KokkosRuntime (or call "
                "Kokkos::initialize) first");
  KokkosRuntimeInfo info;
  info.kokkos_version = fmt::format("{}.{}.{}", KOKKOS_VERSION / 10000, (KOKKOS_VERSION / 100) % 100,
                                    KOKKOS_VERSION % 100);
  info.backend = Kokkos::DefaultExecutionSpace::name();
  info.host_backend = Kokkos::DefaultHostExecutionSpace::name();
  info.concurrency = static_cast<int>(Kokkos::DefaultExecutionSpace().concurrency());
  info.initialized_by_flapfsi = state().initialized_by_us;
  return info;
}

std::string KokkosRuntime::describe() {
  const KokkosRuntimeInfo i = info();
  return fmt::format("Kokkos {}, backend {} (host {}), concurrency {}{}", i.kokkos_version,
                     i.backend, i.host_backend, i.concurrency,
                     i.initialized_by_flapfsi ? "" : ", initialised by the application");
}

}  // namespace flapfsi
