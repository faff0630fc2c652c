// The job's independent tasks in parallel (job_steps.hpp run_tasks): the renders, the figures and the PNG
// encodes, each a task of its own over parallel.hpp's pool.
//
// Why tasks and not parallel loops inside each render: a 512² render or one PNG encode is too short to keep
// two threads busy (the encode is one zlib stream and cannot be split without changing the file), while the
// job has a dozen or more of them, independent. Only who runs a task depends on the threads; what it writes
// never does (parallel.hpp's determinism rule).
#include "job_steps.hpp"

#include "facetex/parallel.hpp"

namespace facetex::job_steps {

Status run_tasks(const std::vector<std::function<Status()>>& tasks, int threads) {
    std::vector<Status> status(tasks.size());
    parallel_for(static_cast<std::int64_t>(tasks.size()), threads,
                 [&](std::int64_t i) { status[static_cast<std::size_t>(i)] = tasks[static_cast<std::size_t>(i)](); });
    for (const Status& s : status)
        if (!s) return s;
    return Status::success();
}

}  // namespace facetex::job_steps
