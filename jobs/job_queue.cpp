#include "jobs/job_queue.h"

#include "storage/sqlite.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace rad::jobs {
namespace {

using nlohmann::json;

// Bumped whenever the table layout changes; a database of another version is refused.
// Version 2 added the client column (a version 1 database is migrated).
constexpr int kSchemaVersion = 2;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  state TEXT NOT NULL,
  scene TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  message TEXT NOT NULL DEFAULT '',
  created_ms INTEGER NOT NULL,
  started_ms INTEGER NOT NULL DEFAULT 0,
  finished_ms INTEGER NOT NULL DEFAULT 0,
  wall_limit_s REAL NOT NULL DEFAULT 0,
  memory_limit_bytes INTEGER NOT NULL DEFAULT 0,
  idempotency_key TEXT UNIQUE,
  progress TEXT NOT NULL DEFAULT '{}',
  executor_ref TEXT NOT NULL DEFAULT '',
  client TEXT NOT NULL DEFAULT ''
);
CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);
)sql";

constexpr const char* kColumns =
    "id, state, scene, attempts, cancel_requested, message, created_ms, started_ms, finished_ms, "
    "wall_limit_s, memory_limit_bytes, progress, executor_ref, client";

// A key is the client's own: the same key from another client is another job.
std::string clientKey(std::string_view client, std::string_view key) {
  return std::string(client) + '\x1f' + std::string(key);
}

int64_t nowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr std::string_view kLabel = "job database";

// The job database's statements and transactions: storage/sqlite.h with this label.
class Statement : public storage::SqliteStatement {
 public:
  Statement(sqlite3* db, const std::string& sql) : SqliteStatement(db, kLabel, sql) {}
};
class Transaction : public storage::SqliteTransaction {
 public:
  explicit Transaction(sqlite3* db) : SqliteTransaction(db, kLabel) {}
};

JobRecord readRecord(const Statement& s) {
  JobRecord job;
  job.id = s.text(0);
  job.state = stateFromName(s.text(1)).value_or(JobState::failed);
  job.scene = s.text(2);
  job.attempts = static_cast<int>(s.integer(3));
  job.cancel_requested = s.integer(4) != 0;
  job.message = s.text(5);
  job.created_ms = s.integer(6);
  job.started_ms = s.integer(7);
  job.finished_ms = s.integer(8);
  job.limits.wall_s = s.real(9);
  job.limits.memory_bytes = static_cast<uint64_t>(s.integer(10));
  job.progress = json::parse(s.text(11), nullptr, false);
  if (job.progress.is_discarded()) job.progress = json::object();
  job.executor_ref = s.text(12);
  job.client = s.text(13);
  return job;
}

}  // namespace

std::string_view stateName(JobState state) {
  switch (state) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::succeeded: return "succeeded";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
  }
  return "failed";
}

std::optional<JobState> stateFromName(std::string_view name) {
  for (const JobState state : kAllStates)
    if (stateName(state) == name) return state;
  return std::nullopt;
}

bool isFinal(JobState state) {
  return state == JobState::succeeded || state == JobState::failed || state == JobState::cancelled;
}

JobQueue::JobQueue(const std::filesystem::path& database)
    : path_(database), db_(storage::openSqlite(database, kLabel)) {
  sqlite3* db = db_.get();
  try {
    execute("PRAGMA journal_mode=WAL");
    execute("PRAGMA synchronous=NORMAL");
    Statement version(db, "PRAGMA user_version");
    version.step();
    const int64_t found = version.integer(0);
    Statement tables(db, "SELECT count(*) FROM sqlite_master");
    tables.step();
    const bool empty = tables.integer(0) == 0;
    if (!empty && found == 1) {
      execute("ALTER TABLE jobs ADD COLUMN client TEXT NOT NULL DEFAULT ''");
      execute(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
    } else if (!empty && found != kSchemaVersion)
      throw std::runtime_error("job database version " + std::to_string(found) + ", this program reads version " +
                               std::to_string(kSchemaVersion));
    execute(kSchema);
    if (empty) execute(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(database.string() + ": " + e.what());
  }
}

JobQueue::~JobQueue() = default;

void JobQueue::execute(const char* sql) const { storage::sqliteExec(db_.get(), kLabel, sql); }

CreatedJob JobQueue::create(const NewJob& request) {
  const std::scoped_lock lock(mutex_);
  Transaction transaction(db_.get());
  const std::string key = clientKey(request.client, request.idempotency_key);
  if (!request.idempotency_key.empty()) {
    Statement existing(db_.get(), std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?");
    existing.bind(1, key);
    if (existing.step()) return {readRecord(existing), false};
  }
  const std::string& id = request.id;
  if (!isJobId(id)) throw std::invalid_argument("not a job id: " + id);
  Statement insert(db_.get(),
                   "INSERT INTO jobs (id, state, scene, created_ms, wall_limit_s, memory_limit_bytes, "
                   "idempotency_key, client) VALUES (?, 'queued', ?, ?, ?, ?, ?, ?)");
  insert.bind(1, id).bind(2, request.scene).bind(3, nowMs()).bind(4, request.limits.wall_s);
  insert.bind(5, static_cast<int64_t>(request.limits.memory_bytes));
  if (request.idempotency_key.empty())
    insert.bindNull(6);
  else
    insert.bind(6, key);
  insert.bind(7, request.client);
  insert.run();
  transaction.commit();
  return {*getLocked(id), true};
}

std::optional<JobRecord> JobQueue::getLocked(std::string_view id) const {
  Statement s(db_.get(), std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return readRecord(s);
}

std::optional<JobRecord> JobQueue::byIdempotencyKey(std::string_view client, std::string_view key) const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?");
  s.bind(1, clientKey(client, key));
  if (!s.step()) return std::nullopt;
  return readRecord(s);
}

std::optional<JobRecord> JobQueue::get(std::string_view id) const {
  const std::scoped_lock lock(mutex_);
  return getLocked(id);
}

std::vector<JobRecord> JobQueue::list(size_t limit, std::string_view after,
                                      const std::optional<std::string>& client) const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), std::string("SELECT ") + kColumns +
                             " FROM jobs WHERE seq > coalesce((SELECT seq FROM jobs WHERE id = ?), 0) "
                             "AND (? IS NULL OR client = ?) ORDER BY seq LIMIT ?");
  s.bind(1, after);
  if (client) s.bind(2, *client).bind(3, *client);
  else s.bindNull(2).bindNull(3);
  s.bind(4, static_cast<int64_t>(std::min<size_t>(limit, 1u << 30)));
  std::vector<JobRecord> jobs;
  while (s.step()) jobs.push_back(readRecord(s));
  return jobs;
}

std::map<JobState, size_t> JobQueue::countByState() const {
  const std::scoped_lock lock(mutex_);
  std::map<JobState, size_t> counts;
  for (const JobState state : kAllStates) counts[state] = 0;
  Statement s(db_.get(), "SELECT state, count(*) FROM jobs GROUP BY state");
  while (s.step())
    if (const auto state = stateFromName(s.text(0))) counts[*state] = static_cast<size_t>(s.integer(1));
  return counts;
}

size_t JobQueue::activeJobsOf(std::string_view client) const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), "SELECT count(*) FROM jobs WHERE client = ? AND state IN ('queued', 'running')");
  s.bind(1, client);
  s.step();
  return static_cast<size_t>(s.integer(0));
}

std::vector<std::string> JobQueue::jobsOf(std::string_view client) const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), "SELECT id FROM jobs WHERE client = ? ORDER BY seq");
  s.bind(1, client);
  std::vector<std::string> ids;
  while (s.step()) ids.push_back(s.text(0));
  return ids;
}

std::map<std::pair<std::string, JobState>, size_t> JobQueue::countByClientAndState() const {
  const std::scoped_lock lock(mutex_);
  std::map<std::pair<std::string, JobState>, size_t> counts;
  Statement s(db_.get(), "SELECT client, state, count(*) FROM jobs GROUP BY client, state");
  while (s.step())
    if (const auto state = stateFromName(s.text(1))) counts[{s.text(0), *state}] = static_cast<size_t>(s.integer(2));
  return counts;
}

std::vector<double> JobQueue::finishedDurations() const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(),
              "SELECT finished_ms - started_ms FROM jobs WHERE state = 'succeeded' AND started_ms > 0");
  std::vector<double> seconds;
  while (s.step()) seconds.push_back(static_cast<double>(s.integer(0)) / 1000.0);
  return seconds;
}

std::optional<JobRecord> JobQueue::claimNext(JobState as, size_t max_running_per_client) {
  const std::scoped_lock lock(mutex_);
  Transaction transaction(db_.get());
  // Running: a worker's, or handed to a scheduler (still queued there).
  Statement next(db_.get(),
                 "SELECT id FROM jobs AS j WHERE state = 'queued' AND executor_ref = '' AND (? = 0 OR "
                 "(SELECT count(*) FROM jobs AS r WHERE r.client = j.client AND (r.state = 'running' OR "
                 "(r.state = 'queued' AND r.executor_ref != ''))) < ?) ORDER BY seq LIMIT 1");
  next.bind(1, static_cast<int64_t>(max_running_per_client)).bind(2, static_cast<int64_t>(max_running_per_client));
  if (!next.step()) return std::nullopt;
  const std::string id = next.text(0);
  Statement claim(db_.get(),
                  "UPDATE jobs SET state = ?, attempts = attempts + 1, started_ms = ?, "
                  "progress = '{}' WHERE id = ?");
  claim.bind(1, stateName(as)).bind(2, nowMs()).bind(3, id).run();
  transaction.commit();
  return getLocked(id);
}

void JobQueue::setExecutorRef(std::string_view id, std::string_view ref) {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), "UPDATE jobs SET executor_ref = ? WHERE id = ?");
  s.bind(1, ref).bind(2, id).run();
}

void JobQueue::setWaiting(std::string_view id, bool waiting) {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(),
              "UPDATE jobs SET state = ? WHERE id = ? AND executor_ref != '' AND state IN ('queued', 'running')");
  s.bind(1, stateName(waiting ? JobState::queued : JobState::running)).bind(2, id).run();
}

std::vector<JobRecord> JobQueue::withExecutorRef() const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), std::string("SELECT ") + kColumns +
                             " FROM jobs WHERE executor_ref != '' AND state IN ('queued', 'running') ORDER BY seq");
  std::vector<JobRecord> jobs;
  while (s.step()) jobs.push_back(readRecord(s));
  return jobs;
}

void JobQueue::setProgress(std::string_view id, const json& progress) {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), "UPDATE jobs SET progress = ? WHERE id = ? AND state IN ('queued', 'running')");
  s.bind(1, progress.dump()).bind(2, id).run();
}

bool JobQueue::remove(std::string_view id) {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(), "DELETE FROM jobs WHERE id = ? AND state IN ('succeeded', 'failed', 'cancelled')");
  s.bind(1, id).run();
  return sqlite3_changes(db_.get()) > 0;
}

std::vector<std::string> JobQueue::endedBefore(int64_t ms) const {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(),
              "SELECT id FROM jobs WHERE state IN ('succeeded', 'failed', 'cancelled') AND finished_ms < ? ORDER BY seq");
  s.bind(1, ms);
  std::vector<std::string> ids;
  while (s.step()) ids.push_back(s.text(0));
  return ids;
}

void JobQueue::finish(std::string_view id, JobState state, std::string_view message) {
  const std::scoped_lock lock(mutex_);
  Statement s(db_.get(),
              "UPDATE jobs SET state = ?, message = ?, finished_ms = ? WHERE id = ? AND state IN ('queued', 'running')");
  s.bind(1, stateName(state)).bind(2, message).bind(3, nowMs()).bind(4, id).run();
}

std::optional<JobRecord> JobQueue::cancel(std::string_view id) {
  const std::scoped_lock lock(mutex_);
  Transaction transaction(db_.get());
  Statement queued(db_.get(),
                   "UPDATE jobs SET state = 'cancelled', message = 'cancelled before it started', "
                   "finished_ms = ? WHERE id = ? AND state = 'queued' AND executor_ref = ''");
  queued.bind(1, nowMs()).bind(2, id).run();
  Statement running(db_.get(), "UPDATE jobs SET cancel_requested = 1 WHERE id = ? AND state IN ('queued', 'running')");
  running.bind(1, id).run();
  transaction.commit();
  return getLocked(id);
}

std::vector<std::string> JobQueue::requeueInterrupted(int max_attempts) {
  const std::scoped_lock lock(mutex_);
  Transaction transaction(db_.get());
  std::vector<std::string> requeued;
  Statement running(db_.get(),
                    "SELECT id, attempts, cancel_requested FROM jobs WHERE state = 'running' AND executor_ref = ''");
  std::vector<std::tuple<std::string, int64_t, bool>> interrupted;
  while (running.step()) interrupted.emplace_back(running.text(0), running.integer(1), running.integer(2) != 0);
  for (const auto& [id, attempts, cancel_requested] : interrupted) {
    const bool give_up = cancel_requested || attempts >= max_attempts;
    Statement update(db_.get(), "UPDATE jobs SET state = ?, message = ?, finished_ms = ? WHERE id = ?");
    const std::string message =
        cancel_requested ? "cancelled (the server stopped while the job was being cancelled)"
        : give_up ? "interrupted " + std::to_string(attempts) + " times by a server stop; giving up"
                  : "restarted after a server stop (attempt " + std::to_string(attempts) + " was interrupted)";
    update.bind(1, stateName(cancel_requested ? JobState::cancelled : give_up ? JobState::failed : JobState::queued));
    update.bind(2, message).bind(3, give_up ? nowMs() : int64_t{0}).bind(4, id).run();
    if (!give_up) requeued.push_back(id);
  }
  transaction.commit();
  return requeued;
}

json toJson(const JobRecord& job) {
  json j = {{"id", job.id},
            {"state", stateName(job.state)},
            {"scene", job.scene},
            {"attempts", job.attempts},
            {"message", job.message},
            {"created_ms", job.created_ms},
            {"progress", job.progress}};
  if (job.started_ms > 0) j["started_ms"] = job.started_ms;
  if (job.finished_ms > 0) j["finished_ms"] = job.finished_ms;
  if (job.cancel_requested && !isFinal(job.state)) j["cancel_requested"] = true;
  if (job.limits.wall_s > 0) j["limits"]["wall_s"] = job.limits.wall_s;
  if (job.limits.memory_bytes > 0) j["limits"]["memory_bytes"] = job.limits.memory_bytes;
  if (!job.executor_ref.empty()) j["executor_ref"] = job.executor_ref;
  if (!job.client.empty()) j["client"] = job.client;
  return j;
}

}  // namespace rad::jobs
