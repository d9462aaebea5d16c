#include "backend.h"

#include "disk_job_store.h"

namespace mds {

md::StatusOr<Backend> open_backend(const ServerConfig& config) {
  Backend backend;
  backend.events = std::make_unique<LocalJobEvents>();
  auto store = std::make_unique<DiskJobStore>(
      DiskStoreOptions{config.data_dir, std::chrono::seconds(config.retention_seconds), config.max_attempts},
      *backend.events);
  MD_ASSIGN_OR_RETURN(backend.queued, store->open());
  backend.store = std::move(store);
  backend.description = "data " + config.data_dir;
  return backend;
}

}  // namespace mds
