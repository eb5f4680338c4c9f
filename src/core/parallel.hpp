// The one thread pool of the library and the one rule for how many threads it uses. Work is
// split into numbered tasks claimed in increasing order; results are combined by the caller in
// task order, so that every result is the same bits on any thread count.
#pragma once
#include <cstdint>
#include <functional>

namespace anyrig {

/// The thread count of CPU work: `requested` where positive, else ANYRIG_CPU_THREADS where set,
/// else the hardware's (1 to 64).
int thread_count(int requested = 0);

/// Runs fn(task, worker) for every task in [0, tasks) on `workers` threads (the caller's among
/// them; worker numbers 0 .. workers-1), tasks claimed in increasing order. After a task throws
/// no new task starts; those already claimed finish, so every task below a failed one has run,
/// and the exception of the lowest failed task is rethrown: the same error on any thread count.
void parallel_for(std::int64_t tasks, int workers, const std::function<void(std::int64_t task, int worker)>& fn);

}  // namespace anyrig
