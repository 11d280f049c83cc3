// SPDX-License-Identifier: MIT
// Internal: a test hook into the threads runParallel() creates for itself.
#pragma once

#include <cstddef>

namespace vertexpipe::detail {

// Called first thing on every thread runParallel() starts for a call without a submitter,
// after the thread's CPU affinity is set and before it runs job `job`. Tests use it to see
// where those threads may run. Null (the default) calls nothing; change it only while no
// runParallel() is running.
using WorkerStartHook = void (*)(size_t job);
void setWorkerStartHook(WorkerStartHook hook);

}  // namespace vertexpipe::detail
