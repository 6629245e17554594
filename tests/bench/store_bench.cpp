// The out-of-core element store (storage/sqlite_store) on a real file: write and read
// throughput for hierarchy-sized records, and the cache hit rate when the store is four times
// the cache, for a uniform random access pattern and for one with locality (most reads near
// the previous one, as a solver that picks cached shooters makes). Numbers are printed.
#include "storage/memory_store.h"
#include "storage/sqlite_store.h"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

namespace {

namespace fs = std::filesystem;
using rad::storage::RecordKey;
using rad::storage::RecordKind;

constexpr size_t kRecordBytes = 4096;  // a surface hierarchy of ~30 elements
constexpr uint64_t kRecords = 16384;   // 64 MiB of records
constexpr size_t kCacheBytes = kRecords * kRecordBytes / 4;

fs::path freshFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("radiosity-store-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  fs::remove(file);
  fs::remove(file.string() + "-wal");
  fs::remove(file.string() + "-shm");
  return file;
}

std::vector<std::byte> record(uint64_t id) { return std::vector<std::byte>(kRecordBytes, static_cast<std::byte>(id)); }

void fill(rad::storage::ElementStore& store) {
  for (uint64_t id = 0; id < kRecords; ++id) store.put({RecordKind::hierarchy, id}, record(id));
  store.checkpoint();
}

void BM_StoreWrite(benchmark::State& state) {
  for (auto _ : state) {
    rad::storage::SqliteStoreOptions options;
    options.cache_bytes = kCacheBytes;
    rad::storage::SqliteStore store(freshFile("write.sqlite"), options);
    fill(store);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * kRecords * kRecordBytes));
  state.counters["records_per_s"] = benchmark::Counter(static_cast<double>(state.iterations() * kRecords), benchmark::Counter::kIsRate);
}

// state.range(0): 0 uniform random reads, 1 reads with locality (90% within 64 records of the last).
void BM_StoreRead(benchmark::State& state) {
  const fs::path file = freshFile("read.sqlite");
  rad::storage::SqliteStoreOptions options;
  options.cache_bytes = kCacheBytes;
  rad::storage::SqliteStore store(file, options);
  fill(store);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<uint64_t> any(0, kRecords - 1);
  std::uniform_int_distribution<int> near(-64, 64);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  uint64_t last = 0;
  const auto before = store.counters();
  size_t reads = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1024; ++i) {
      const bool local = state.range(0) == 1 && coin(rng) < 0.9;
      last = local ? static_cast<uint64_t>(std::clamp<int64_t>(static_cast<int64_t>(last) + near(rng), 0, kRecords - 1)) : any(rng);
      benchmark::DoNotOptimize(store.get({RecordKind::hierarchy, last}));
      ++reads;
    }
  }
  const auto after = store.counters();
  const double hits = static_cast<double>(after.hits - before.hits), misses = static_cast<double>(after.misses - before.misses);
  state.counters["hit_rate"] = hits / (hits + misses);
  state.counters["store_over_cache"] = static_cast<double>(kRecords * kRecordBytes) / kCacheBytes;
  state.counters["reads_per_s"] = benchmark::Counter(static_cast<double>(reads), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<int64_t>(reads * kRecordBytes));
}

void BM_MemoryStoreRead(benchmark::State& state) {
  rad::storage::MemoryStore store;
  fill(store);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<uint64_t> any(0, kRecords - 1);
  size_t reads = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1024; ++i) benchmark::DoNotOptimize(store.get({RecordKind::hierarchy, any(rng)}));
    reads += 1024;
  }
  state.counters["reads_per_s"] = benchmark::Counter(static_cast<double>(reads), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<int64_t>(reads * kRecordBytes));
}

BENCHMARK(BM_StoreWrite)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_StoreRead)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_MemoryStoreRead)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
