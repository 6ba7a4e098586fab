// Parsing speed of the RINEX observation reader on the ESBC day (2880 epochs, 30 s, 6 systems):
// plain RINEX (uncompressed copy in the temp dir), the same gzip-compressed, and CRINEX + gzip.
// Bytes processed = uncompressed plain RINEX size, so the MB/s figures compare directly.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/stat.h>

#include "gilnav/io/rinex_obs.hpp"
#include "gilnav/io/text_file.hpp"

namespace {

const std::string kDir = std::string(GILNAV_SHARED_DATA) + "/esbc-2020-177/obs/";
const std::string kRnxGz = kDir + "ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
const std::string kCrxGz = kDir + "ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz";

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

// Uncompressed copy of the plain file (made once, removed at exit); empty when the data are absent.
struct PlainCopy {
  std::string path;
  PlainCopy() {
    if (!exists(kRnxGz)) return;
    const char* tmp = std::getenv("TMPDIR");
    path = std::string(tmp ? tmp : "/tmp") + "/gilnav_bench_esbc.rnx";
    const std::string text = gilnav::read_text_file(kRnxGz);
    std::ofstream(path, std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  ~PlainCopy() {
    if (!path.empty()) std::remove(path.c_str());
  }
};

const std::string& plain_copy() {
  static const PlainCopy copy;
  return copy.path;
}

int64_t plain_size() {
  struct stat st {};
  return plain_copy().empty() || ::stat(plain_copy().c_str(), &st) != 0 ? 0 : static_cast<int64_t>(st.st_size);
}

void stream_file(benchmark::State& state, const std::string& path) {
  if (path.empty() || !exists(path)) {
    state.SkipWithError("ESBC data absent (../shared/data/esbc-2020-177); benchmark skipped");
    return;
  }
  size_t signals = 0;
  for (auto _ : state) {
    gilnav::RinexObsReader r(path);
    gilnav::ObsEpoch ep;
    size_t n = 0;
    while (r.next(ep)) n += ep.signals.size();
    signals = n;
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * plain_size());
  state.counters["signals"] = static_cast<double>(signals);
}

void BM_RinexObsPlain(benchmark::State& state) { stream_file(state, plain_copy()); }
void BM_RinexObsPlainGzip(benchmark::State& state) { stream_file(state, kRnxGz); }
void BM_RinexObsCrinexGzip(benchmark::State& state) { stream_file(state, kCrxGz); }

void BM_RinexObsPlainWholeFile(benchmark::State& state) {
  if (plain_copy().empty()) {
    state.SkipWithError("ESBC data absent (../shared/data/esbc-2020-177); benchmark skipped");
    return;
  }
  for (auto _ : state) {
    gilnav::RinexObsData d = gilnav::read_rinex_obs(plain_copy());
    benchmark::DoNotOptimize(d.epochs.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * plain_size());
}

}  // namespace

BENCHMARK(BM_RinexObsPlain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RinexObsPlainGzip)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RinexObsCrinexGzip)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RinexObsPlainWholeFile)->Unit(benchmark::kMillisecond);
