#include "run/run_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/csv.hpp"
#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "core/input_file.hpp"
#include "protocols/observables.hpp"
#include "core/output_target.hpp"
#include "core/state_io.hpp"
#include "run/vtk_frames.hpp"

namespace clump2d {

SeriesRowValues series_row_values(const Scene& s, const Observation& o, double energy_error) {
  return {static_cast<long long>(s.step), s.time, std::string(current_stage(s).name), o, s.elastic_energy, s.energy,
          energy_error, s.dt, s.max_overlap_ratio};
}

std::string format_series_row(const Scene& s, const Observation& o, double energy_error) {
  return format_series_row(series_row_values(s, o, energy_error));
}

std::string encode_run_section(long long run_start_step, const RunCost& spent, const std::vector<SeriesRow>& rows,
                               const std::string& tail) {
  StateWriter w;
  w.i64(run_start_step);
  w.f64(spent.cpu_s);
  w.f64(spent.wall_s);
  w.i64(spent.processes);
  w.u64(rows.size());
  for (const SeriesRow& r : rows) {
    w.i64(r.step);
    w.f64(r.eps_a);
    w.f64(r.eps_v);
    w.f64(r.sin_phi);
    w.str(r.stage);
  }
  return w.buffer() + tail;
}

void decode_run_section(const std::string& data, const std::string& origin, long long& run_start_step, RunCost& spent,
                        std::vector<SeriesRow>& rows, std::string& tail) {
  if (data.empty()) throw InputError(origin, "", "checkpoint has no series rows (not written by `clump2d run`)");
  StateReader r(data, origin);
  run_start_step = r.i64();
  spent.cpu_s = r.f64();
  spent.wall_s = r.f64();
  spent.processes = r.i64();
  if (!(spent.cpu_s >= 0.0) || !(spent.wall_s >= 0.0) || !std::isfinite(spent.cpu_s) || !std::isfinite(spent.wall_s) ||
      spent.processes < 0)
    throw InputError(origin, "", "checkpoint's run cost is negative or not finite");
  const std::uint64_t n = r.u64();
  if (n > data.size()) throw InputError(origin, "", "checkpoint's series section is corrupt");
  rows.clear();
  rows.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    SeriesRow row;
    row.step = r.i64();
    row.eps_a = r.f64();
    row.eps_v = r.f64();
    row.sin_phi = r.f64();
    row.stage = r.str();
    rows.push_back(row);
  }
  tail = r.rest();
}

std::string kept_series_text(const std::filesystem::path& partial, const std::vector<SeriesRow>& rows, long long step) {
  std::error_code ec;
  if (!std::filesystem::exists(partial, ec))
    throw InputError(partial.string(), "",
                     "the partial series of the interrupted run is missing: --resume cannot rebuild the rows written "
                     "before the checkpoint (start the run again without --resume)");
  check_input_file(partial, "partial series", kMaxTextBytes);
  std::ifstream in(partial);
  if (!in) throw InputError(partial.string(), "", "cannot open the partial series");
  std::string line, text;
  std::getline(in, line);
  if (line != series_header()) throw InputError(partial.string(), "", "partial series has another header: not this run's");
  std::size_t k = 0;
  const std::size_t columns = split_csv_line(line).size();
  while (std::getline(in, line)) {
    // A torn last line (the kill came mid-write; only rows after the checkpoint's can be) has
    // fewer fields: it ends the rows to keep.
    const std::vector<std::string> fields = split_csv_line(line);
    if (fields.size() != columns) break;
    long long st = -1;
    try {
      st = std::stoll(fields[0]);
    } catch (const std::exception&) {
      st = -1;
    }
    if (st < 0 || st > step) break;
    if (k >= rows.size() || rows[k].step != st)
      throw InputError(partial.string(), "",
                       "partial series does not match the checkpoint: row " + std::to_string(k + 1) + " is step " +
                           std::to_string(st) + ", the checkpoint's is " +
                           (k < rows.size() ? std::to_string(rows[k].step) : std::string("none")));
    text += line + "\n";
    ++k;
  }
  if (k != rows.size())
    throw InputError(partial.string(), "",
                     "partial series does not match the checkpoint: it holds " + std::to_string(k) + " rows up to step " +
                         std::to_string(step) + ", the checkpoint " + std::to_string(rows.size()));
  return text;
}

void SeriesFile::open(const std::filesystem::path& path, const std::string& initial_text) {
  path_ = path;
  out_.open(path, std::ios::trunc);
  if (!out_) throw OutputError("cannot create " + path.string() + ": " + std::strerror(errno));
  write(initial_text);
  flush();
}

void SeriesFile::write(const std::string& text) {
  out_ << text;
  if (!out_) throw OutputError("cannot write " + path_.string() + " (disk full or file-size limit?)");
}

void SeriesFile::flush() {
  out_.flush();
  if (!out_) throw OutputError("cannot write " + path_.string() + " (disk full or file-size limit?)");
}

void SeriesFile::close() {
  if (!out_.is_open()) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || !out_) throw OutputError("cannot write " + path_.string() + " (disk full or file-size limit?)");
}

namespace {

bool is_temporary(const std::string& name) {
  const std::size_t k = name.rfind(".tmp.");
  if (k == std::string::npos || k + 5 >= name.size()) return false;
  for (std::size_t i = k + 5; i < name.size(); ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  return true;
}

bool is_run_output(const std::string& name) {
  static const char* const kFiles[] = {"summary.json",      "series.csv",         "series.columns.json",
                                       "timing.json",       "series.failed.csv",  "checkpoint.state",
                                       ".series.csv.partial", "assembly.csv",     "assembly.types.csv", "failure.json"};
  for (const char* f : kFiles)
    if (name == f) return true;
  auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
  auto ends = [&](const char* x) {
    const std::size_t n = std::strlen(x);
    return name.size() >= n && name.compare(name.size() - n, n, x) == 0;
  };
  // snapshot_*.vtk: the legacy snapshots of runs before the XML ones.
  return (starts("snapshot_") && (ends(".vtp") || ends(".vtk"))) || (starts("state_") && ends(".state")) ||
         is_vtk_series_file(name) || is_temporary(name);
}

}  // namespace

void check_run_outputs_replaceable(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  auto refuse = [&](const std::filesystem::path& p, const std::string& why) {
    throw InputError(dir.string(), "--out",
                     "'" + p.string() + "' " + why +
                         ": a run replaces only regular files (remove it or choose another --out); nothing written");
  };
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!is_run_output(name) && name != "vtk") continue;
    const std::string why = output_target_refusal(entry.path());
    if (name == "vtk") {
      // The frames' folder: a real directory (a link would send the frames elsewhere).
      if (!why.empty() && why != "is a directory") refuse(entry.path(), why);
      continue;
    }
    if (!why.empty()) refuse(entry.path(), why);
  }
  const std::filesystem::path vtk = dir / "vtk";
  if (output_target_refusal(vtk) != "is a directory") return;
  for (const auto& entry : std::filesystem::directory_iterator(vtk, ec))
    if (const std::string why = output_target_refusal(entry.path()); !why.empty() && entry.path().extension() == ".vtp")
      refuse(entry.path(), why);
}

void clear_run_outputs(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  clear_vtk_frames(dir);
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file(ec) && is_run_output(name)) {
      std::filesystem::remove(entry.path(), ec);
      if (ec) throw OutputError("cannot remove the earlier run's " + entry.path().string() + ": " + ec.message());
    }
  }
}

void remove_temporary_files(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (is_temporary(entry.path().filename().string())) std::filesystem::remove(entry.path(), ec);
}

}  // namespace clump2d
