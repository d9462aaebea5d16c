#include "preview_renderer.h"

#include "io/mesh_io.h"

namespace mds {

namespace {

const char* colour_name(md::PreviewColour c) {
  return c == md::PreviewColour::kClass ? "class" : c == md::PreviewColour::kSaliency ? "saliency" : "plain";
}

}  // namespace

PreviewRenderer::PreviewRenderer(JobStore& store, PreviewRendererOptions options)
    : store_(store), options_(options), thread_([this] { run(); }) {}

PreviewRenderer::~PreviewRenderer() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    for (Task& t : queue_) t.done.set_value(md::Unavailable("the server is shutting down"));
    queue_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

md::StatusOr<std::string> PreviewRenderer::render(const JobRecord& job, const md::PreviewOptions& picture) {
  const std::string key = job.id + "/" + colour_name(picture.colour) + "/" + std::to_string(picture.size);
  std::future<md::StatusOr<std::string>> result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto hit = by_key_.find(key); hit != by_key_.end()) {
      pictures_.splice(pictures_.begin(), pictures_, hit->second);  // now the most recently used
      return hit->second->second;
    }
    if (stopping_) return md::Unavailable("the server is shutting down");
    if (queue_.size() >= options_.queue_capacity) return md::Unavailable("every preview slot is busy; retry");
    queue_.push_back(Task{job, picture, key, {}});
    result = queue_.back().done.get_future();
  }
  wake_.notify_one();
  return result.get();
}

void PreviewRenderer::forget(const std::string& job_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = pictures_.begin(); it != pictures_.end();) {
    if (it->first.rfind(job_id + "/", 0) == 0) {
      cached_bytes_ -= it->second.size();
      by_key_.erase(it->first);
      it = pictures_.erase(it);
    } else {
      ++it;
    }
  }
}

md::StatusOr<std::string> PreviewRenderer::draw(const Task& task) {
  MD_ASSIGN_OR_RETURN(std::shared_ptr<const ByteSource> source, store_.open_result(task.job.id));
  std::string bytes;
  bytes.reserve(source->size());
  while (bytes.size() < source->size()) {
    const std::size_t before = bytes.size();
    if (!source->read(before, std::min<std::size_t>(source->size() - before, 4u << 20), bytes) ||
        bytes.size() == before)
      return md::Unavailable("the result could not be read from the store; retry");
  }
  MD_ASSIGN_OR_RETURN(md::MeshDocument doc, md::read_mesh(bytes, task.job.params.output, options_.limits));
  return md::render_preview(doc, task.picture);
}

void PreviewRenderer::keep(const std::string& key, const std::string& png) {
  if (png.size() > options_.cache_bytes || by_key_.count(key)) return;
  pictures_.emplace_front(key, png);
  by_key_[key] = pictures_.begin();
  cached_bytes_ += png.size();
  while (cached_bytes_ > options_.cache_bytes) {  // the least recently used go first
    cached_bytes_ -= pictures_.back().second.size();
    by_key_.erase(pictures_.back().first);
    pictures_.pop_back();
  }
}

void PreviewRenderer::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    Task task = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    md::StatusOr<std::string> png = draw(task);
    lock.lock();
    if (png.ok()) keep(task.key, png.value());
    task.done.set_value(std::move(png));
  }
}

}  // namespace mds
