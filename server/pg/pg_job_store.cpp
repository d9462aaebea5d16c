#include "pg_job_store.h"

#include <pqxx/pqxx>

#include <set>

#include "pg_job_events.h"

namespace mds {

namespace {

// A job row as the record codec's JSON (record_from_json), so that the codec stays in one place.
// Unqualified names are the row's: usable in SELECT ... FROM meshdenoise_jobs j and in RETURNING.
const std::string kRecordJson = R"sql(json_strip_nulls(json_build_object(
  'id', id, 'state', state, 'params', params, 'input_format', input_format, 'input_bytes', input_bytes,
  'created_ms', (extract(epoch from created) * 1000)::bigint,
  'started_ms', (extract(epoch from started) * 1000)::bigint,
  'finished_ms', (extract(epoch from finished) * 1000)::bigint,
  'progress', progress, 'stage', stage, 'iteration', iteration, 'total_iterations', total_iterations,
  'result_bytes', result_bytes, 'statistics', statistics, 'attempts', attempts, 'version', version,
  'error', error, 'idempotency_key', idempotency_key, 'owner', owner,
  'cancel_requested', cancel_requested))::text)sql";

// A queued job's place: the queued jobs created before it, in the whole cluster.
const std::string kQueuePosition = R"sql(CASE WHEN j.state = 'queued' THEN (SELECT count(*)
  FROM meshdenoise_jobs q WHERE q.state = 'queued' AND (q.created, q.id) < (j.created, j.id)) ELSE -1 END)sql";

// The rows a worker holds: its own, in the attempt it claimed, still running.
const std::string kOwned = " WHERE id = $1 AND owner = $2 AND attempts = $3 AND state = 'running' ";

// For the frequent writes whose loss in a database crash is harmless (a claim, progress, a lease
// renewal, a lost worker's job queued again: each is redone or found out by the next): no wait
// for the disk. Uploads, outcomes and cancellations are committed durably.
const char* const kAsyncCommit = "SET LOCAL synchronous_commit TO OFF";

constexpr long kCreateLock = 0x6d647175;  // "mdqu": serialises the cluster's queue-bound check

void notify(pqxx::transaction_base& tx, const std::string& topic) {
  tx.exec_params("SELECT pg_notify($1, $2)", kNotifyChannel, topic);
}

md::StatusOr<JobRecord> parse_record(const pqxx::field& text, int queue_position = -1) {
  const nlohmann::json j = nlohmann::json::parse(text.c_str(), nullptr, false);
  std::optional<JobRecord> record = record_from_json(j);
  if (!record) return md::Status(md::StatusCode::kInternal, "the database holds an unreadable job record");
  record->queue_position = queue_position;
  return std::move(*record);
}

md::Status no_such_job(const std::string& id) { return md::NotFound("no job " + id.substr(0, 64)); }

// Appends `n` bytes of the large object `object` from `offset` to `out` (fewer at its end).
void append_bytes(pqxx::dbtransaction& tx, pqxx::oid object, std::size_t offset, std::size_t n,
                  std::string& out) {
  pqxx::largeobjectaccess blob(tx, object, std::ios::in);
  blob.seek(static_cast<pqxx::largeobjectaccess::size_type>(offset), std::ios::beg);
  const std::size_t start = out.size();
  out.resize(start + n);
  const auto got = blob.read(out.data() + start, static_cast<pqxx::largeobjectaccess::size_type>(n));
  out.resize(start + static_cast<std::size_t>(std::max<long>(got, 0)));
}

// The large object of a blob; none when the blob is gone.
std::optional<pqxx::oid> blob_object(pqxx::transaction_base& tx, const std::string& blob) {
  const pqxx::result r = tx.exec_params("SELECT object FROM meshdenoise_blobs WHERE id = $1", blob);
  if (r.empty()) return std::nullopt;
  return r[0][0].as<pqxx::oid>();
}

// A result read a window at a time as it is sent; the window last read is kept for the next
// pieces. A deleted job's blobs stay a while (orphaned), so a download under way finishes.
class BlobSource final : public ByteSource {
 public:
  BlobSource(PgPool& pool, std::string blob, std::size_t size, std::size_t window_bytes)
      : pool_(pool), blob_(std::move(blob)), size_(size), window_bytes_(window_bytes) {}
  std::size_t size() const override { return size_; }
  bool read(std::size_t offset, std::size_t n, std::string& out) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    while (n > 0) {
      const std::size_t window = offset / window_bytes_;
      if (window != cached_window_ && !fetch(window)) return false;
      const std::size_t from = offset - window * window_bytes_;
      if (from >= cached_.size()) return false;
      const std::size_t take = std::min(n, cached_.size() - from);
      out.append(cached_, from, take);
      offset += take;
      n -= take;
    }
    return true;
  }

 private:
  bool fetch(std::size_t window) const {
    std::string bytes;
    bool found = false;
    const md::Status s = pool_.run([&](pqxx::connection& c) {
      pqxx::work tx(c);  // large objects are read inside a transaction
      const std::optional<pqxx::oid> object = blob_object(tx, blob_);
      if (!object) return;
      const std::size_t from = window * window_bytes_;
      append_bytes(tx, *object, from, std::min(window_bytes_, size_ - std::min(size_, from)), bytes);
      found = true;
    });
    if (!s.ok() || !found) return false;
    cached_ = std::move(bytes);
    cached_window_ = window;
    return true;
  }

  PgPool& pool_;
  std::string blob_;
  std::size_t size_, window_bytes_;
  mutable std::mutex mutex_;
  mutable std::string cached_;
  mutable std::size_t cached_window_ = ~std::size_t{0};
};

}  // namespace

PgJobStore::PgJobStore(PgStoreOptions options, PgPool& pool) : options_(options), pool_(pool) {}

std::string PgJobStore::write_blob(pqxx::dbtransaction& tx, std::string_view bytes) {
  const std::string id = random_job_id();  // 128 random bits, as a job's id
  pqxx::largeobjectaccess blob(tx, std::ios::out);
  for (std::size_t offset = 0; offset < bytes.size(); offset += options_.chunk_bytes)
    blob.write(bytes.data() + offset, static_cast<pqxx::largeobjectaccess::size_type>(
                                          std::min(options_.chunk_bytes, bytes.size() - offset)));
  tx.exec_params("INSERT INTO meshdenoise_blobs (id, object, bytes) VALUES ($1, $2, $3)", id, blob.id(),
                 static_cast<long>(bytes.size()));
  return id;
}

md::StatusOr<std::optional<JobRecord>> PgJobStore::select_one(const std::string& column,
                                                              const std::string& value) {
  std::optional<md::StatusOr<JobRecord>> found;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::read_transaction tx(c);
    const pqxx::result r = tx.exec_params("SELECT " + kRecordJson + ", " + kQueuePosition +
                                              " FROM meshdenoise_jobs j WHERE j." + column + " = $1",
                                          value);
    if (!r.empty()) found = parse_record(r[0][0], r[0][1].as<int>());
  }));
  if (!found) return std::optional<JobRecord>();
  MD_ASSIGN_OR_RETURN(JobRecord record, std::move(*found));
  return std::optional<JobRecord>(std::move(record));
}

md::StatusOr<JobRecord> PgJobStore::get(const std::string& id) {
  if (!is_valid_job_id(id)) return no_such_job(id);
  MD_ASSIGN_OR_RETURN(std::optional<JobRecord> job, select_one("id", id));
  if (!job) return no_such_job(id);
  return std::move(*job);
}

md::StatusOr<JobPage> PgJobStore::list(std::size_t limit, const std::optional<JobCursor>& after) {
  // The order of JobCursor: created_ms as the record codec has it, then id; one row past the
  // page says whether another follows.
  const std::string created_ms = "(extract(epoch from created) * 1000)::bigint";
  std::vector<md::StatusOr<JobRecord>> rows;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    rows.clear();
    pqxx::read_transaction tx(c);
    const pqxx::result r = tx.exec_params(
        "SELECT " + kRecordJson + ", " + kQueuePosition + " FROM meshdenoise_jobs j WHERE $1 OR (" +
            created_ms + ", id) < ($2, $3) ORDER BY " + created_ms + " DESC, id DESC LIMIT $4",
        !after, after ? after->created_ms : 0, after ? after->id : std::string(),
        static_cast<long>(limit + 1));
    for (const pqxx::row& row : r) rows.push_back(parse_record(row[0], row[1].as<int>()));
  }));
  JobPage page;
  for (std::size_t i = 0; i < rows.size() && i < limit; ++i) {
    MD_ASSIGN_OR_RETURN(JobRecord record, std::move(rows[i]));
    page.jobs.push_back(std::move(record));
  }
  if (rows.size() > limit && !page.jobs.empty()) page.next = cursor_of(page.jobs.back());
  return page;
}

md::StatusOr<std::optional<JobRecord>> PgJobStore::find_by_key(const std::string& idempotency_key) {
  return select_one("idempotency_key", idempotency_key);
}

md::StatusOr<JobStore::Created> PgJobStore::create(const NewJob& request) {
  if (!request.idempotency_key.empty()) {
    MD_ASSIGN_OR_RETURN(std::optional<JobRecord> first, find_by_key(request.idempotency_key));
    if (first) return Created{std::move(*first), true};
  }
  const md::Status queue_full = md::Unavailable("the job queue is full; retry later");
  std::size_t queued = 0;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::read_transaction tx(c);
    queued = tx.exec1("SELECT count(*) FROM meshdenoise_jobs WHERE state = 'queued'")[0].as<std::size_t>();
  }));
  if (queued >= request.queue_capacity) return queue_full;  // before sending the bytes
  const JobRecord job =
      new_job_record(request.params, request.input_format, request.input.size(), request.idempotency_key);
  bool full = false, inserted = false;
  const md::Status s = pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    // The upload and its job row in one transaction: a failure anywhere leaves neither.
    const std::string blob = write_blob(tx, request.input);
    // One bound for the whole cluster: creations take turns for the count and the insert only.
    tx.exec("SELECT pg_advisory_xact_lock(" + std::to_string(kCreateLock) + ")");
    full = tx.exec1("SELECT count(*) FROM meshdenoise_jobs WHERE state = 'queued'")[0].as<std::size_t>() >=
           request.queue_capacity;
    if (full) return;  // rolled back
    inserted = !tx.exec_params(
                      "INSERT INTO meshdenoise_jobs (id, state, params, input_format, input_bytes, "
                      "input_blob, total_iterations, idempotency_key) VALUES ($1, 'queued', $2::jsonb, $3, "
                      "$4, $5, $6, NULLIF($7, '')) ON CONFLICT (idempotency_key) DO NOTHING RETURNING id",
                      job.id, to_wire(job.params.to_stored_json()), md::format_name(job.input_format),
                      static_cast<long>(job.input_bytes), blob, job.total_iterations, job.idempotency_key)
                    .empty();
    if (!inserted) return;
    notify(tx, kQueueTopic);
    tx.commit();
  });
  if (!s.ok()) return md::Status(s.code(), "cannot store the upload: " + s.message());
  if (full) return queue_full;
  if (!inserted) {
    MD_ASSIGN_OR_RETURN(std::optional<JobRecord> first, find_by_key(request.idempotency_key));
    if (first) return Created{std::move(*first), true};  // a request with the same key won the race
    return md::Unavailable("the upload raced with a deletion of its key's job; retry");
  }
  MD_ASSIGN_OR_RETURN(JobRecord created, get(job.id));
  return Created{std::move(created), false};
}

md::StatusOr<std::string> PgJobStore::read_input(const std::string& id) {
  std::string bytes;
  bool found = false;
  std::size_t size = 0;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    const pqxx::result r = tx.exec_params(
        "SELECT b.object, b.bytes FROM meshdenoise_jobs j JOIN meshdenoise_blobs b ON b.id = j.input_blob "
        "WHERE j.id = $1",
        id);
    if (r.empty()) return;
    found = true;
    size = r[0][1].as<std::size_t>();
    bytes.reserve(size);  // the input is held once; read a window at a time into it
    for (std::size_t offset = 0; offset < size; offset += options_.chunk_bytes)
      append_bytes(tx, r[0][0].as<pqxx::oid>(), offset, std::min(options_.chunk_bytes, size - offset), bytes);
  }));
  if (!found) return no_such_job(id);
  if (bytes.size() != size)
    return md::Status(md::StatusCode::kInternal, "the job's input is incomplete in the database");
  return bytes;
}

md::StatusOr<std::shared_ptr<const ByteSource>> PgJobStore::open_result(const std::string& id) {
  std::optional<std::pair<std::string, std::size_t>> result;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::read_transaction tx(c);
    const pqxx::result r = tx.exec_params(
        "SELECT result_blob, result_bytes FROM meshdenoise_jobs WHERE id = $1 AND state = 'succeeded' AND "
        "result_blob IS NOT NULL",
        id);
    if (!r.empty()) result.emplace(r[0][0].as<std::string>(), r[0][1].as<std::size_t>());
  }));
  if (!result) return md::NotFound("the result has expired or was deleted");
  return std::shared_ptr<const ByteSource>(
      std::make_shared<BlobSource>(pool_, result->first, result->second, options_.chunk_bytes));
}

md::StatusOr<JobRecord> PgJobStore::cancel(const std::string& id) {
  if (!is_valid_job_id(id)) return no_such_job(id);
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    // In SET, `state` is the value before the update.
    const pqxx::result r = tx.exec_params(
        "UPDATE meshdenoise_jobs SET "
        "stage = CASE WHEN state = 'queued' THEN 'cancelled' ELSE stage END, "
        "finished = CASE WHEN state = 'queued' THEN clock_timestamp() ELSE finished END, "
        "cancel_requested = (state = 'running'), "
        "state = CASE WHEN state = 'queued' THEN 'cancelled' ELSE state END, "
        "version = version + 1 "
        "WHERE id = $1 AND (state = 'queued' OR (state = 'running' AND NOT cancel_requested)) RETURNING id",
        id);
    if (!r.empty()) notify(tx, id);
    tx.commit();
  }));
  return get(id);
}

md::Status PgJobStore::remove(const std::string& id) {
  bool found = false;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    const pqxx::result gone = tx.exec_params(
        "DELETE FROM meshdenoise_jobs WHERE id = $1 RETURNING input_blob, coalesce(result_blob, '')", id);
    if (gone.empty()) return;
    found = true;
    tx.exec_params("UPDATE meshdenoise_blobs SET orphaned = clock_timestamp() WHERE id IN ($1, $2)",
                   gone[0][0].as<std::string>(), gone[0][1].as<std::string>());
    notify(tx, id);
    tx.commit();
  }));
  return found ? md::Status::Ok() : no_such_job(id);
}

md::StatusOr<std::size_t> PgJobStore::expire() {
  std::size_t removed = 0;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    // Every replica runs this; a row is deleted by one of them (the others find it gone).
    const pqxx::result gone = tx.exec_params(
        "WITH gone AS (DELETE FROM meshdenoise_jobs WHERE finished IS NOT NULL AND state IN ('succeeded', "
        "'failed', 'cancelled') AND finished < clock_timestamp() - make_interval(secs => $1) "
        "RETURNING id, input_blob, result_blob), "
        "orphaned AS (UPDATE meshdenoise_blobs b SET orphaned = clock_timestamp() FROM gone "
        "WHERE b.id = gone.input_blob OR b.id = gone.result_blob) "
        "SELECT id FROM gone",
        static_cast<double>(options_.retention.count()));
    for (const pqxx::row& row : gone) notify(tx, row[0].as<std::string>());
    removed = gone.size();
    // Blobs of deleted jobs, once downloads under way have had time to finish.
    tx.exec(
        "WITH gone AS (DELETE FROM meshdenoise_blobs WHERE orphaned < clock_timestamp() - interval '10 minutes' "
        "RETURNING object) SELECT lo_unlink(object) FROM gone");
    tx.commit();
  }));
  return removed;
}

md::StatusOr<std::map<JobState, std::size_t>> PgJobStore::count_by_state() {
  std::map<JobState, std::size_t> counts;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::read_transaction tx(c);
    for (const pqxx::row& row : tx.exec("SELECT state, count(*) FROM meshdenoise_jobs GROUP BY state"))
      if (auto state = state_from_name(row[0].as<std::string>())) counts[*state] = row[1].as<std::size_t>();
  }));
  return counts;
}

md::Status PgJobStore::ready() {
  std::lock_guard<std::mutex> lock(probe_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - probed_at_ >= std::chrono::seconds(1)) {  // at most one probe a second
    probed_at_ = now;
    probe_ = pool_.run([](pqxx::connection& c) {
      pqxx::nontransaction tx(c);
      tx.exec("SELECT 1");
    });
  }
  return probe_;
}

md::StatusOr<std::optional<JobRecord>> PgJobStore::claim(const std::string& owner) {
  std::optional<md::StatusOr<JobRecord>> claimed;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    tx.exec(kAsyncCommit);
    // SKIP LOCKED: workers of all replicas claim at once, each a different job, none waiting.
    const pqxx::result r = tx.exec_params(
        "UPDATE meshdenoise_jobs j SET state = 'running', stage = 'reading', owner = $1, "
        "started = clock_timestamp(), attempts = j.attempts + 1, cancel_requested = false, "
        "lease_expires = clock_timestamp() + make_interval(secs => $2), progress = 0, iteration = 0, "
        "version = j.version + 1 "
        "WHERE j.id = (SELECT id FROM meshdenoise_jobs WHERE state = 'queued' ORDER BY created, id LIMIT 1 "
        "FOR UPDATE SKIP LOCKED) RETURNING " +
            kRecordJson,
        owner, static_cast<double>(options_.lease.count()));
    if (r.empty()) return;
    claimed = parse_record(r[0][0]);
    if (claimed->ok()) notify(tx, claimed->value().id);
    tx.commit();
  }));
  if (!claimed) return std::optional<JobRecord>();
  MD_ASSIGN_OR_RETURN(JobRecord job, std::move(*claimed));
  return std::optional<JobRecord>(std::move(job));
}

md::StatusOr<bool> PgJobStore::update(const JobRecord& job) {
  bool owned = false, cancel = false;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    tx.exec(kAsyncCommit);
    const pqxx::result r = tx.exec_params(
        "UPDATE meshdenoise_jobs SET progress = GREATEST(progress, $4), stage = $5, "
        "iteration = $6, total_iterations = $7, "
        "lease_expires = clock_timestamp() + make_interval(secs => $8), version = version + 1" +
            kOwned + "RETURNING cancel_requested",
        job.id, job.owner, job.attempts, job.progress, job.stage, job.iteration, job.total_iterations,
        static_cast<double>(options_.lease.count()));
    owned = !r.empty();
    if (!owned) return;
    cancel = r[0][0].as<bool>();
    notify(tx, job.id);
    tx.commit();
  }));
  if (!owned) return no_such_job(job.id);
  return cancel;
}

md::StatusOr<Heartbeat> PgJobStore::heartbeat(const std::string& owner,
                                              const std::vector<std::string>& running) {
  Heartbeat beat;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    std::string ids = "{";
    for (const std::string& id : running) ids += (ids.size() > 1 ? "," : "") + id;  // ids are hex: no quoting
    ids += "}";
    std::set<std::string> held;
    {
      pqxx::work tx(c);
      tx.exec(kAsyncCommit);
      const pqxx::result r = tx.exec_params(
          "UPDATE meshdenoise_jobs SET lease_expires = clock_timestamp() + make_interval(secs => $3) "
          "WHERE owner = $1 AND state = 'running' AND id = ANY($2::text[]) RETURNING id, cancel_requested",
          owner, ids, static_cast<double>(options_.lease.count()));
      tx.commit();
      for (const pqxx::row& row : r) {
        held.insert(row[0].as<std::string>());
        if (row[1].as<bool>()) beat.cancel.push_back(row[0].as<std::string>());
      }
    }
    for (const std::string& id : running)
      if (!held.count(id)) beat.lost.push_back(id);
    requeue_expired(c);
  }));
  return beat;
}

std::size_t PgJobStore::requeue_expired(pqxx::connection& c) {
  pqxx::work tx(c);
  tx.exec(kAsyncCommit);
  const std::string last = "attempts >= " + std::to_string(options_.max_attempts);
  const std::string ends = "(cancel_requested OR " + last + ")";
  const std::string new_state =
      "CASE WHEN cancel_requested THEN 'cancelled' WHEN " + last + " THEN 'failed' ELSE 'queued' END";
  const Problem lost =
      make_problem(500, "interrupted: the replica running this job stopped or lost the database " +
                            std::to_string(options_.max_attempts) +
                            " times (the server's --max-attempts); submit it again");
  // Two replicas sweeping at once: the second finds the row changed and leaves it.
  const pqxx::result r = tx.exec_params(
      "UPDATE meshdenoise_jobs SET state = " + new_state + ", stage = " + new_state +
          ", finished = CASE WHEN " + ends + " THEN clock_timestamp() END, started = CASE WHEN " + ends +
          " THEN started END, error = CASE WHEN NOT cancel_requested AND " + last +
          " THEN $1::jsonb END, progress = CASE WHEN " + ends +
          " THEN progress ELSE 0 END, owner = NULL, lease_expires = NULL, cancel_requested = false, "
          "version = version + 1 WHERE state = 'running' AND lease_expires < clock_timestamp() RETURNING id, state",
      to_wire(lost.to_json()));
  bool requeued = false;
  for (const pqxx::row& row : r) {
    notify(tx, row[0].as<std::string>());
    requeued = requeued || row[1].as<std::string>() == "queued";
  }
  if (requeued) notify(tx, kQueueTopic);
  tx.commit();
  return r.size();
}

md::Status PgJobStore::finish(const JobRecord& job, const std::string* result) {
  bool owned = false;
  // The result and the state that says it is there, in one transaction. A job whose
  // cancellation was asked (202) ends cancelled, even when its run got to the end first.
  const std::string new_state = "(CASE WHEN cancel_requested THEN 'cancelled' ELSE $4 END)";
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    const std::string blob = result ? write_blob(tx, *result) : std::string();
    const pqxx::result r = tx.exec_params(
        "UPDATE meshdenoise_jobs SET state = " + new_state + ", stage = " + new_state +
            ", error = CASE WHEN cancel_requested THEN NULL ELSE NULLIF($5, '')::jsonb END, "
            "statistics = NULLIF($6, 'null')::jsonb, finished = clock_timestamp(), owner = NULL, "
            "lease_expires = NULL, result_blob = CASE WHEN cancel_requested THEN NULL ELSE NULLIF($7, '') END, "
            "result_bytes = CASE WHEN cancel_requested THEN 0 ELSE $8 END, "
            "progress = CASE WHEN $4 = 'succeeded' AND NOT cancel_requested THEN 1 ELSE progress END, "
            "cancel_requested = false, version = version + 1" +
            kOwned + "RETURNING result_blob IS NOT NULL",
        job.id, job.owner, job.attempts, state_name(job.state),
        job.error ? to_wire(job.error->to_json()) : std::string(), to_wire(job.statistics), blob,
        static_cast<long>(result ? result->size() : 0));
    owned = !r.empty();
    if (!owned) return;                        // rolled back, the result with it
    if (!blob.empty() && !r[0][0].as<bool>())  // cancelled meanwhile: its result is not kept
      tx.exec_params(
          "WITH gone AS (DELETE FROM meshdenoise_blobs WHERE id = $1 RETURNING object) "
          "SELECT lo_unlink(object) FROM gone",
          blob);
    notify(tx, job.id);
    tx.commit();
  }));
  return owned ? md::Status::Ok() : no_such_job(job.id);
}

md::Status PgJobStore::release(const JobRecord& job) {
  bool owned = false;
  MD_RETURN_IF_ERROR(pool_.run([&](pqxx::connection& c) {
    pqxx::work tx(c);
    owned = !tx.exec_params(
                   "UPDATE meshdenoise_jobs SET state = 'queued', stage = 'queued', owner = NULL, "
                   "lease_expires = NULL, attempts = attempts - 1, started = NULL, progress = 0, "
                   "iteration = 0, version = version + 1" +
                       kOwned + "RETURNING id",
                   job.id, job.owner, job.attempts)
                 .empty();
    if (owned) {
      notify(tx, job.id);
      notify(tx, kQueueTopic);
    }
    tx.commit();
  }));
  return owned ? md::Status::Ok() : no_such_job(job.id);
}

}  // namespace mds
