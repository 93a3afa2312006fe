// SPDX-License-Identifier: MIT
#pragma once
/// @file thread_pool.hpp
/// The threads kernel dispatches run on (parallel.hpp): the calling thread plus threads - 1
/// workers, kept for the process's life. Host tasks stay on OpenMP (they may throw and call
/// anything); kernels come here, because an OpenMP region ends in a barrier that waits for every
/// thread of the team, and a thread the OS has descheduled (another process busy on its core)
/// holds every dispatch up for its time slice. Here it does not:
///
/// - **Claimed, not assigned.** A job is a fixed number of chunks (a dispatch's static chunks:
///   the decomposition, hence every reduction's bits, depend on the thread count only, as
///   before). The caller and the workers claim chunks from one atomic ticket (epoch, next chunk,
///   chunk count in one word); the caller waits only for chunks another thread has claimed and
///   not yet finished, never for a thread that has not woken up.
/// - **Solo mode.** A worker descheduled in the middle of its chunk still makes the caller wait.
///   When the caller waited longer than it worked (and more than 100 us), the pool runs the next
///   dispatches on the caller alone for a back-off period, so a busy neighbour costs a
///   thread's share of the work, not a time slice per dispatch. The chunks stay the same, so the
///   results do too. (A stall costs milliseconds, a parallel dispatch saves tens of
///   microseconds: parallel pays only while stalls are rarer than about one in a hundred.)
///   Two causes, told apart by the stall's length: another runnable thread of this machine
///   took the worker's core for a scheduler time slice (1.5 ms or more; 4 ms at HZ = 250) —
///   then the back-off starts at 2 ms and grows four-fold while such stalls recur within 4096
///   parallel dispatches, to 1 s, because with a neighbour busy solo beats two threads even
///   between stalls (three threads on two cores run at 2/3 speed each: at the peer tube turn's
///   two-core speed-up, 1.65, that is 1.1 x one core before the time slice each preemption of
///   a worker mid-chunk costs the caller; measured, such mixed phases were slower than solo,
///   perf/README.md); or a shorter pause (a kernel thread, the hypervisor) — then 2 ms alone and no
///   growth, as the next one is no more likely.
///   A neighbour is also looked for without a stall: before the first parallel dispatch after a
///   solo period (and the first of all), /proc/loadavg's count of runnable threads beyond the
///   caller and the awake workers, the least of three looks 20 us apart (a neighbour that
///   matters is runnable all along, a kernel thread only for a moment), sends the pool solo
///   again when those and the pool's threads are more than the CPUs the process may use.
///   initialize's yield_to_neighbours = false turns solo mode off.
/// - Workers spin briefly for the next job, then sleep on a futex (Linux); the caller wakes
///   sleepers with one system call per dispatch when there are any.
///
/// Not reentrant: one dispatch at a time (a dispatch from a host task's thread runs in that
/// thread, parallel.hpp).

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace ctrfe::exec::detail {

/// chunks chunks of work: run(context, c) for every c in [0, chunks), each exactly once.
struct ChunkJob {
  void (*run)(const void* context, int chunk) noexcept = nullptr;
  const void* context = nullptr;
  int chunks = 0;
};

class ThreadPool {
 public:
  /// The process's pool.
  static ThreadPool& instance();

  /// threads - 1 workers (the caller is the first thread); 1 stops them all.
  void resize(int threads);
  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  /// Leaves solo mode and forgets past stalls (initialize does, so a test starts afresh);
  /// `adaptive` false: never solo.
  void reset_solo(bool adaptive = true) {
    adaptive_ = adaptive;
    solo_until_ = 0;
    backoff_ = 0;
    clean_run_ = 0;
    probe_ = true;
  }
  /// Runs the job and returns when every chunk has run.
  void run(const ChunkJob& job) noexcept;

  ~ThreadPool();

 private:
  ThreadPool() = default;
  /// A worker's loop: waits for a job of an epoch after `seen`, claims its chunks, until stop.
  void work(int index, std::uint32_t seen);
  /// Claims and runs chunks of the job of `epoch` until none is left; returns how many it ran.
  int claim(std::uint32_t epoch) noexcept;

  std::vector<std::thread> workers_;
  // (epoch << 32) | (chunks << 16) | next chunk: a claim succeeds only for the live epoch.
  std::atomic<std::uint64_t> ticket_{0};
  std::atomic<int> done_{0};
  // Bumped at each publication: what sleeping workers wait on (a 32-bit word: a futex itself).
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<int> sleepers_{0};  // workers in (or about to enter) the futex wait
  std::atomic<bool> stop_{false};
  ChunkJob job_;
  std::uint32_t epoch_ = 0;
  // Solo mode (see the file comment), in steady-clock nanoseconds.
  std::int64_t solo_until_ = 0;
  std::int64_t backoff_ = 0;
  int clean_run_ = 0;     // parallel dispatches since the last stall
  int usable_cpus_ = 1;   // CPUs this process may run on (its affinity mask), set by resize
  bool probe_ = true;     // look at the machine's load before the next parallel dispatch
  bool adaptive_ = true;  // solo mode allowed
  /// Runnable threads of this machine beyond the caller and the workers awake (procfs), 0 if
  /// unreadable.
  int others_runnable() const noexcept;
  /// Solo from `now` for the (grown) back-off.
  void go_solo(std::int64_t now) noexcept;
};

/// The pool thread running the calling code: 0 for the caller of a dispatch (and any thread
/// outside the pool), 1 .. threads - 1 for the workers.
int pool_thread_index();

}  // namespace ctrfe::exec::detail
