// SPDX-License-Identifier: MIT
#include "core/exec/thread_pool.hpp"

#include <fcntl.h>
#include <linux/futex.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>

namespace ctrfe::exec::detail {

namespace {

constexpr std::uint64_t pack(std::uint32_t epoch, int chunks, int next) {
  return (std::uint64_t(epoch) << 32) | (std::uint64_t(chunks) << 16) | std::uint64_t(next);
}
constexpr std::uint32_t epoch_of(std::uint64_t t) { return std::uint32_t(t >> 32); }
constexpr int chunks_of(std::uint64_t t) { return int((t >> 16) & 0xffff); }
constexpr int next_of(std::uint64_t t) { return int(t & 0xffff); }

/// Spins before a worker sleeps, or before the caller yields while it waits: a pause is some tens
/// of cycles, so a few thousand cover the gaps between the dispatches of a Krylov iteration
/// (microseconds) without holding a core for long when there is no work.
constexpr int kSpins = 4000;
/// Solo mode's back-off: from 2 ms, four-fold when a neighbour's stall (or look) comes within
/// kCleanRun parallel dispatches of the last, to at most 1 s.
constexpr std::int64_t kFirstBackoff = 2'000'000, kMaxBackoff = 1'000'000'000;
constexpr std::int64_t kStallFloor = 100'000;  // a wait below 100 us is not a stall
// A wait this long is a scheduler's time slice (4 ms at HZ = 250; 1 - 10 ms in general) given to
// another runnable thread: a neighbour. Shorter ones are a kernel thread's or the hypervisor's.
constexpr std::int64_t kSliceStall = 1'500'000;
constexpr int kCleanRun = 4096;

thread_local int t_pool_index = 0;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// The futex on the wake word (Linux): std::atomic's wait and notify are not used, libstdc++ 12's
// can miss a wake-up of a waiter on a word it does not own the futex of.
void futex_wait(std::atomic<std::uint32_t>& word, std::uint32_t expected) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAIT_PRIVATE, expected, nullptr,
          nullptr, 0);
}
void futex_wake_all(std::atomic<std::uint32_t>& word) {
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&word), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr,
          nullptr, 0);
}

/// Threads runnable on this machine now (the numerator of /proc/loadavg's fourth field, the
/// reader included), or -1.
int runnable_threads() noexcept {
  const int fd = open("/proc/loadavg", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  char text[128];
  const ssize_t got = read(fd, text, sizeof text - 1);
  close(fd);
  if (got <= 0) return -1;
  text[got] = '\0';
  int runnable = 0, total = 0;
  return std::sscanf(text, "%*f %*f %*f %d/%d", &runnable, &total) == 2 ? runnable : -1;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

int pool_thread_index() { return t_pool_index; }

ThreadPool& ThreadPool::instance() {
  // Never destroyed: a dispatch from a static destructor still finds its pool; the workers are
  // stopped by the process's exit.
  static ThreadPool* pool = new ThreadPool;
  return *pool;
}

ThreadPool::~ThreadPool() { resize(1); }

void ThreadPool::resize(int threads) {
  threads = std::max(threads, 1);
  cpu_set_t allowed;
  usable_cpus_ = sched_getaffinity(0, sizeof allowed, &allowed) == 0
                     ? CPU_COUNT(&allowed)
                     : int(std::max(1u, std::thread::hardware_concurrency()));
  if (threads == this->threads()) return;
  if (!workers_.empty()) {
    stop_.store(true, std::memory_order_release);
    ticket_.store(pack(++epoch_, 0, 0), std::memory_order_release);
    wake_.fetch_add(1);
    futex_wake_all(wake_);
    for (std::thread& w : workers_) w.join();
    workers_.clear();
    stop_.store(false, std::memory_order_release);
  }
  // Each worker starts from the epoch of now: a job or a stop published before it runs is new
  // to it.
  for (int i = 1; i < threads; ++i)
    workers_.emplace_back([this, i, epoch = epoch_] { work(i, epoch); });
}

void ThreadPool::work(int index, std::uint32_t seen) {
  t_pool_index = index;
  for (;;) {
    std::uint64_t t = ticket_.load(std::memory_order_acquire);
    for (int spins = 0; epoch_of(t) == seen; t = ticket_.load(std::memory_order_acquire)) {
      if (spins < kSpins) {
        ++spins;
        cpu_relax();
        continue;
      }
      // Sleep until the next publication: take the wake word and count as a sleeper first, then
      // look again (seq_cst, against the caller's publish-then-check), so that a job published
      // in between is seen here or changes the word, and the futex wait returns at once.
      const std::uint32_t w = wake_.load();
      sleepers_.fetch_add(1);
      if (epoch_of(ticket_.load()) == seen && !stop_.load()) futex_wait(wake_, w);
      sleepers_.fetch_sub(1);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = epoch_of(t);
    claim(seen);
  }
}

int ThreadPool::claim(std::uint32_t epoch) noexcept {
  int ran = 0;
  std::uint64_t t = ticket_.load(std::memory_order_acquire);
  for (;;) {
    if (epoch_of(t) != epoch || next_of(t) >= chunks_of(t)) return ran;
    if (!ticket_.compare_exchange_weak(t, t + 1, std::memory_order_acq_rel,
                                       std::memory_order_acquire))
      continue;
    // The claimed chunk is not done, so the job is live and job_ still describes it.
    const ChunkJob job = job_;
    job.run(job.context, next_of(t));
    done_.fetch_add(1, std::memory_order_release);
    ++ran;
    t = ticket_.load(std::memory_order_acquire);
  }
}

void ThreadPool::run(const ChunkJob& job) noexcept {
  if (job.chunks <= 0) return;
  const auto solo = [&job] {
    for (int c = 0; c < job.chunks; ++c) job.run(job.context, c);
  };
  const std::int64_t start = now_ns();
  if (workers_.empty() || job.chunks == 1 || start < solo_until_) return solo();
  // Before the first parallel dispatch after a solo period (and the first of all): is another
  // process of this machine runnable? Then stay alone without paying a stall to learn it.
  if (adaptive_ && probe_) {
    probe_ = false;
    // A neighbour takes a core the pool's threads would use only when, with them, more threads
    // are runnable than this process may run on (on a large machine others may well fit).
    if (others_runnable() > usable_cpus_ - threads()) {
      go_solo(start);
      return solo();
    }
  }
  job_ = job;
  done_.store(0, std::memory_order_relaxed);
  ticket_.store(pack(++epoch_, job.chunks, 0), std::memory_order_release);
  wake_.fetch_add(1);
  if (sleepers_.load() > 0) futex_wake_all(wake_);  // a system call only when a worker sleeps
  const int mine = claim(epoch_);
  const std::int64_t own_end = now_ns();
  // Only chunks another thread claimed can be outstanding here.
  for (int spins = 0; done_.load(std::memory_order_acquire) < job.chunks; ++spins) {
    if (spins < kSpins)
      cpu_relax();
    else
      std::this_thread::yield();
  }
  const std::int64_t end = now_ns();
  const std::int64_t waited = end - own_end, worked = own_end - start;
  if (adaptive_ && waited > kStallFloor && waited > worked) {
    // A worker was descheduled in the middle of its chunk: the caller alone for a while, how
    // long by the cause (the file comment).
    if (waited >= kSliceStall) {
      go_solo(end);
    } else {
      solo_until_ = end + kFirstBackoff;
      probe_ = true;
    }
  } else if (mine < job.chunks) {
    ++clean_run_;
  }
}

void ThreadPool::go_solo(std::int64_t now) noexcept {
  backoff_ =
      clean_run_ < kCleanRun && backoff_ > 0 ? std::min(4 * backoff_, kMaxBackoff) : kFirstBackoff;
  solo_until_ = now + backoff_;
  clean_run_ = 0;
  probe_ = true;  // look at the machine again before going parallel
}

int ThreadPool::others_runnable() const noexcept {
  // The least of three looks 20 us apart: a neighbour that matters is runnable all along, a
  // kernel thread or a worker on its way out of the futex only for a moment.
  int least = INT_MAX;
  for (int look = 0; look < 3 && least > 0; ++look) {
    if (look > 0) {
      const std::int64_t until = now_ns() + 20'000;
      while (now_ns() < until) cpu_relax();
    }
    const int runnable = runnable_threads();
    if (runnable < 0) return 0;  // no procfs: the stalls alone decide
    const int awake_workers = threads() - 1 - sleepers_.load();
    least = std::min(least, runnable - 1 - std::max(awake_workers, 0));
  }
  return least;
}

}  // namespace ctrfe::exec::detail
