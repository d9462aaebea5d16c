// The pictures of GET /v1/jobs/{id}/preview.png, drawn off the connection threads: one thread
// reads the job's result from the store and renders it, a few requests wait their turn (more
// are refused with kUnavailable), and the pictures made are kept, within a byte budget and
// least recently used first out, for the next request of the same job, colour and size. A
// deleted job's pictures are dropped (and never served: the route finds the job first).
#pragma once

#include <condition_variable>
#include <deque>
#include <future>
#include <list>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "io/read_limits.h"
#include "job_store.h"
#include "render/preview.h"

namespace mds {

struct PreviewRendererOptions {
  md::ReadLimits limits;                // for reading a result back
  std::size_t cache_bytes = 32u << 20;  // pictures kept
  std::size_t queue_capacity = 4;       // requests waiting for the renderer
};

class PreviewRenderer {
 public:
  PreviewRenderer(JobStore& store, PreviewRendererOptions options);
  ~PreviewRenderer();  // stops the thread after the picture under way

  // The PNG of the succeeded `job`'s result; waits while it is drawn.
  md::StatusOr<std::string> render(const JobRecord& job, const md::PreviewOptions& picture);
  void forget(const std::string& job_id);

 private:
  struct Task {
    JobRecord job;
    md::PreviewOptions picture;
    std::string key;
    std::promise<md::StatusOr<std::string>> done;
  };
  md::StatusOr<std::string> draw(const Task& task);
  void keep(const std::string& key, const std::string& png);  // under mutex_
  void run();

  JobStore& store_;
  PreviewRendererOptions options_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  bool stopping_ = false;
  // The cache: most recently used first; the map points into the list.
  std::list<std::pair<std::string, std::string>> pictures_;
  std::map<std::string, std::list<std::pair<std::string, std::string>>::iterator> by_key_;
  std::size_t cached_bytes_ = 0;
  std::thread thread_;
};

}  // namespace mds
