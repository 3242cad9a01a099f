#include "run/runner.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/cell_collapse_error.hpp"
#include "core/engine.hpp"
#include "core/input_error.hpp"
#include "protocols/observables.hpp"
#include "protocols/protocol.hpp"
#include "core/parallel.hpp"
#include "core/spatial_order.hpp"
#include "core/state_io.hpp"
#include "run/energy_ledger_check.hpp"
#include "run/run_guards.hpp"
#include "run/result_schema.hpp"
#include "run/progress.hpp"
#include "run/run_outputs.hpp"
#include "run/series_recorder.hpp"
#include "run/vtk_frames.hpp"
#include "shapes/assembly.hpp"

namespace clump2d {

namespace {

namespace fs = std::filesystem;

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

void write_snapshot(const Scene& s, const GrainDisplacement& moved, const fs::path& dir, const std::string& tag) {
  write_vtk_frame(s, moved.displacements(s), dir / ("snapshot_" + tag));
  save_state_file(s, dir / ("state_" + tag + ".state"));
}

// Test hook (tests/test_cli_resume.cpp): CLUMP2D_TEST_INTERRUPT="<what>@<step>" interrupts the run
// at that step, deterministically: kill (SIGKILL after the step), term / int (the signal, handled
// as a user's would be), checkpoint (SIGKILL half way through the checkpoint write), rename
// (SIGKILL after the checkpoint's temporary file is written, before the rename).
struct InterruptHook {
  std::string what;
  long long step = -1;
  InterruptHook() {
    const char* e = std::getenv("CLUMP2D_TEST_INTERRUPT");
    if (!e) return;
    const std::string v = e;
    const auto at = v.find('@');
    if (at == std::string::npos) return;
    what = v.substr(0, at);
    step = std::atoll(v.c_str() + at + 1);
  }
  bool at(const char* w, long long s) const { return step == s && what == w; }
};

// The checkpoint: the full state and the runner's section (where the run started, its rows, the
// grain displacements of the VTK output).
void write_checkpoint(const Scene& s, const fs::path& path, long long run_start, const RunCost& spent,
                      const std::vector<SeriesRow>& rows, const GrainDisplacement& moved, const InterruptHook& hook) {
  StateWriter tail;
  moved.save(tail);
  const std::string section = encode_run_section(run_start, spent, rows, tail.buffer());
  if (hook.at("checkpoint", s.step) || hook.at("rename", s.step)) {
    // Reproduce a kill during the write: a temporary file, half (checkpoint) or whole (rename).
    const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
    save_state_file(s, tmp, section);
    if (hook.what == "checkpoint") fs::resize_file(tmp, fs::file_size(tmp) / 2);
    std::raise(SIGKILL);
  }
  save_state_file(s, path, section);
}

std::string json_reasons(const std::vector<std::string>& reasons) {
  std::string out;
  for (const std::string& r : reasons) out += (out.empty() ? "" : "; ") + r;
  return out;
}

// Everything of one run that is not the scene: its output directory, rows, clock origin.
struct RunState {
  fs::path dir, partial, checkpoint;
  long long run_start = 0;
  std::vector<SeriesRow> rows;
  std::string kept_series;  // resumed: the partial series' rows up to the checkpoint
  std::string displacement_section;  // resumed: the checkpoint's GrainDisplacement ("" before it had one)
  RunCost earlier;  // resumed: what the earlier processes spent up to the checkpoint
  VtkSeries frames{"", 0};  // the VTK time series (resumed: checked against the checkpoint)
};

// Loads the checkpoint or the --from state and sets up the engines, then (a fresh run) creates the
// output directory, clears an earlier run's files and writes the assembly. Every input is checked
// before the disk is touched, so an input error (exit 2) writes, creates and deletes nothing.
// Returns what the state load restored (for the message).
StateLoadReport prepare_run(LoadedScene& loaded, const RunOptions& opt, RunState& run) {
  Scene& s = loaded.scene;
  StateLoadReport report;
  std::error_code ec;
  if (opt.resume && opt.from_state)
    throw InputError(opt.from_state->string(), "--from", "--from and --resume exclude each other (--resume continues "
                                                          "the checkpoint in --out; --from starts a new run from a state)");
  check_run_outputs_replaceable(run.dir);
  if (opt.resume) {
    if (!fs::exists(run.checkpoint, ec)) throw InputError(run.checkpoint.string(), "", "no checkpoint to resume from");
    report = load_state_file(s, run.checkpoint, StateUse::resume);
    decode_run_section(report.runner, run.checkpoint.string(), run.run_start, run.earlier, run.rows,
                       run.displacement_section);
    run.kept_series = kept_series_text(run.partial, run.rows, s.step);
    setup_engines(s, false);
    run.frames = VtkSeries(run.dir, loaded.settings.vtk_interval);
    run.frames.resume(s.step, run.run_start);
    return report;
  }
  if (fs::exists(run.dir, ec) && !fs::is_directory(run.dir, ec))
    throw InputError(run.dir.string(), "--out", "exists and is not a directory");
  if (opt.from_state) {
    // A state inside --out would be deleted by the clearing below (and could be overwritten by a
    // snapshot of the same name): an input is never touched.
    const fs::path parent = fs::absolute(*opt.from_state, ec).parent_path();
    if (fs::is_directory(run.dir, ec) && fs::equivalent(parent, run.dir, ec))
      throw InputError(opt.from_state->string(), "--from", "the state lies in the output directory " + run.dir.string() +
                                                            ", which this run clears: copy it elsewhere or choose another --out");
    // The scene's grain order applies to the loaded grains too (the state keeps the numbering of
    // the run that wrote it); a renumbered state cannot keep the engines' per-grain state.
    const bool renumber = loaded.settings.spatial_grain_order;
    report = load_state_file(s, *opt.from_state, renumber ? StateUse::mechanics : StateUse::continue_run);
    if (renumber) order_grains_spatially(s);
  }
  run.run_start = s.step;
  setup_engines(s, true);
  run.frames = VtkSeries(run.dir, loaded.settings.vtk_interval);
  // Inputs are valid: what an earlier run left goes, so that this run's failure cannot leave an old
  // result looking current.
  fs::create_directories(run.dir, ec);
  if (ec) throw OutputError("cannot create the output directory " + run.dir.string() + ": " + ec.message());
  clear_run_outputs(run.dir);
  if (loaded.assembly) {
    // Written only now, for a run whose scene, state and engine setup passed (never by --dry-run,
    // a failed read or a failed setup).
    if (!opt.from_state) write_assembly_csv(*loaded.assembly, run.dir / "assembly.csv");
    if (!loaded.assembly->save_to.empty()) write_assembly_csv(*loaded.assembly, loaded.assembly->save_to);
  }
  return report;
}

// summary.json's record of the run (into j): the scene, the end state, the validity verdict, the
// energy ledger, the shear results and the protocols' own keys.
void summary_record(const LoadedScene& loaded, const std::vector<std::string>& invalid,
                    const std::optional<ShearMetrics>& shear, bool failed, nlohmann::ordered_json& j) {
  const Scene& s = loaded.scene;
  const SceneSettings& set = loaded.settings;
  j["scene"] = set.name;
  j["scene_file"] = s.scene_file;
  j["case_sha256"] = s.scene_hash;
  j["seed"] = s.seed;
  j["version"] = CLUMP2D_VERSION;
  j["steps"] = s.step;
  j["time_s"] = s.time;
  j["dt_s"] = s.dt;
  // Timings are not part of the reproducible record (summary.json is byte-identical to an
  // uninterrupted run's, on any thread count): they go to timing.json beside it.
  j["timing"] = "timing.json";
  j["grains"] = s.grains.size();
  j["elements"] = s.elements.size();
  j["stop_reason"] = failed ? "numerical failure" : (s.stop_reason.empty() ? "step limit" : s.stop_reason);
  j["valid"] = invalid.empty();
  j["invalid_reasons"] = invalid;
  j["pipeline"] = loaded.pipeline;
  if (!s.grain_type_names.empty()) j["grain_types"] = s.grain_type_names;
  const EnergyLedger& e = s.energy;
  j["energy"] = {{"boundary_work", e.boundary_work},
                 {"gravity_work", e.gravity_work},
                 {"elastic", s.elastic_energy},
                 {"kinetic", s.kinetic_energy()},
                 {"friction_dissipation", e.friction_dissipation},
                 {"viscous_dissipation", e.viscous_dissipation},
                 {"local_damping_dissipation", e.local_damping_dissipation},
                 {"dashpot_dissipation", e.dashpot_dissipation}};
  if (shear) write_shear_metrics(*shear, j);
  for (const Protocol* protocol : protocols_of(s)) {
    const std::string extra = protocol->summary_json();
    if (extra.empty()) continue;
    const auto parsed = nlohmann::ordered_json::parse(extra);
    for (auto it = parsed.begin(); it != parsed.end(); ++it) j[it.key()] = it.value();
  }
}

// timing.json: the whole run's cost (a resumed run adds what its earlier processes spent up to the
// checkpoint it continues; the steps an interrupted process made after its last checkpoint are not
// counted) and this process's.
std::string timing_record(const Scene& s, const RunOptions& opt, const RunState& run, double wall, double cpu,
                          long long stepped) {
  nlohmann::ordered_json t;
  t["wall_time_s"] = run.earlier.wall_s + wall;
  t["cpu_time_s"] = run.earlier.cpu_s + cpu;  // all threads
  t["processes"] = run.earlier.processes + 1;
  t["wall_time_s_this_process"] = wall;
  t["cpu_time_s_this_process"] = cpu;
  t["threads"] = step_threads();
  t["resumed"] = opt.resume;
  t["steps_this_process"] = stepped;
  t["ns_per_element_step_wall"] =
      stepped > 0 && s.elements.size() > 0 ? 1e9 * wall / (static_cast<double>(stepped) * static_cast<double>(s.elements.size())) : 0.0;
  return t.dump(2) + "\n";
}

// Results, in the output directory, after the loop: series.csv, summary.json and timing.json.
// Anything that fails to write takes the others with it (nothing may look complete).
void write_results(LoadedScene& loaded, const RunOptions& opt, RunState& run, const std::vector<std::string>& invalid,
                   const std::optional<ShearMetrics>& shear, const std::string& blow_up, double wall, double cpu,
                   long long stepped, nlohmann::ordered_json& j) {
  const Scene& s = loaded.scene;
  const bool failed = !blow_up.empty();
  summary_record(loaded, invalid, shear, failed, j);
  const fs::path series = run.dir / (failed ? "series.failed.csv" : "series.csv");
  try {
    fs::rename(run.partial, series);
    if (failed) {
      // No result at all: the rows for diagnosis under a name no tool reads as a series, and what
      // happened in failure.json (no summary.json: a numerical failure is not a result).
      nlohmann::ordered_json f;
      f["valid"] = false;
      f["exit_code"] = 3;
      f["reason"] = blow_up;
      f["steps"] = s.step;
      f["stage"] = current_stage(s).name;
      f["series"] = series.filename().string();
      write_file_atomic(run.dir / "failure.json", f.dump(2) + "\n");
    } else {
      write_file_atomic(run.dir / "series.columns.json", series_units_json());
      write_file_atomic(run.dir / "timing.json", timing_record(s, opt, run, wall, cpu, stepped));
      // Test hook (tests/test_cli_output_integrity.cpp): the last write fails, as on a full disk.
      if (std::getenv("CLUMP2D_TEST_FAIL_SUMMARY_WRITE")) throw OutputError("cannot write summary.json (test hook)");
      write_file_atomic(run.dir / "summary.json", j.dump(2) + "\n");  // last: its presence means complete
    }
  } catch (const std::exception& ex) {
    std::error_code ec;
    for (const char* f : {"summary.json", "timing.json", "series.columns.json", "failure.json"}) fs::remove(run.dir / f, ec);
    // A result's series goes back to being the partial one, beside the checkpoint: --resume needs
    // both to continue (exit code 5 promises it), and a partial file is never read as a result.
    if (!failed && !fs::exists(run.partial, ec) && fs::exists(series, ec)) fs::rename(series, run.partial, ec);
    if (fs::exists(series, ec)) fs::remove(series, ec);
    throw OutputError(ex.what());
  }
  std::error_code ec;
  fs::remove(run.checkpoint, ec);
  remove_temporary_files(run.dir);
}

// What the step loop of one run carries from step to step (run_scene's locals, by reference).
struct StepLoop {
  Scene& s;
  const SceneSettings& set;
  RunState& run;
  SeriesFile& series;
  SeriesRecorder& recorder;
  GrainDisplacement& moved;
  Progress& progress;
  const InterruptHook& hook;
  const std::vector<const Protocol*>& protocols;
  std::clock_t cpu0;
  std::chrono::steady_clock::time_point t0;
  std::vector<std::string> snapshotted;  // stage-end snapshots written
  std::string blow_up;                   // a numerical failure's reason ("" = none)
};

// The run's cost so far, this process included (for the checkpoint and timing.json).
RunCost spent_so_far(const StepLoop& l) {
  RunCost c = l.run.earlier;
  c.cpu_s += static_cast<double>(std::clock() - l.cpu0) / CLOCKS_PER_SEC;
  c.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - l.t0).count();
  c.processes += 1;
  return c;
}

// The outputs of one step after it was made: stage-end snapshots, VTK frames, series rows,
// checkpoints and progress.
void after_step(StepLoop& l) {
  Scene& s = l.s;
  if (l.moved.due(s)) l.moved.sample(s);
  for (const Protocol* protocol : l.protocols)
    if (const std::string tag = protocol->stage_end_tag(); !tag.empty()) {
      l.moved.mark(s);  // the next stage's strain reference may be set on this state
      if (!l.set.snapshots) continue;
      l.moved.sample(s);
      write_snapshot(s, l.moved, l.run.dir, tag);
      l.snapshotted.push_back(tag);
    }
  if (l.run.frames.due(s.step)) {
    l.moved.sample(s);
    l.run.frames.write(s, l.moved.displacements(s));
  }
  if (s.step % l.set.output_interval == 0 || s.stop_requested) l.recorder.record(s);
  if (l.set.checkpoint_interval > 0 && s.step % l.set.checkpoint_interval == 0) {
    l.series.flush();
    write_checkpoint(s, l.run.checkpoint, l.run.run_start, spent_so_far(l), l.run.rows, l.moved, l.hook);
  }
  l.progress.update();
}

// Steps to the end of the run, a numerical failure (l.blow_up) or a signal; returns the result of
// an interrupted run (its checkpoint written), nothing otherwise.
std::optional<RunResult> run_steps(StepLoop& l) {
  Scene& s = l.s;
  const StepGuard guard(s);
  while (s.step - l.run.run_start < s.max_steps && !s.stop_requested) {
    try {
      step_once(s);
    } catch (const CellCollapseError& e) {
      l.blow_up = "numerical failure at step " + std::to_string(s.step + 1) + ": " + e.what() +
                  " (the cell was compressed below the collider's limit: a crushed packing)";
      l.recorder.record(s);
      return std::nullopt;
    }
    l.recorder.complete_first_row(s);
    if (const std::string why = guard.check(s); !why.empty()) {
      l.blow_up = "numerical blow-up at step " + std::to_string(s.step) + ": " + why;
      l.recorder.record(s);
      return std::nullopt;
    }
    after_step(l);
    if (l.hook.at("kill", s.step)) std::raise(SIGKILL);
    if (l.hook.at("term", s.step)) std::raise(SIGTERM);
    if (l.hook.at("int", s.step)) std::raise(SIGINT);
    if (const int sig = g_signal.load(); sig != 0) {
      l.series.flush();
      write_checkpoint(s, l.run.checkpoint, l.run.run_start, spent_so_far(l), l.run.rows, l.moved, l.hook);
      l.progress.finish();
      RunResult result;
      result.exit_code = sig == SIGTERM ? kExitTerminate : kExitInterrupt;
      result.message = std::string(sig == SIGTERM ? "terminated" : "interrupted") + " at step " + std::to_string(s.step) +
                       "; checkpoint written to " + l.run.checkpoint.string() + " (continue with --resume)";
      return result;
    }
  }
  return std::nullopt;
}

// Why the finished run is not a valid result: a numerical failure, the protocols' criteria, the
// energy ledger, a spike peak. The shear results (run/result_schema.cpp) are a biaxial test's, from
// the full-precision rows so that the summary agrees with the series; a failed run has none.
std::vector<std::string> invalid_reasons(const StepLoop& l, std::optional<ShearMetrics>& shear) {
  std::vector<std::string> invalid;
  if (!l.blow_up.empty()) invalid.push_back(l.blow_up);
  for (const Protocol* protocol : l.protocols)
    for (const std::string& r : protocol->invalid_reasons()) invalid.push_back(r);
  if (l.blow_up.empty())
    for (const std::string& r : energy_ledger_reasons(l.s)) invalid.push_back(r);
  if (l.blow_up.empty() &&
      std::any_of(l.protocols.begin(), l.protocols.end(), [](const Protocol* p) { return p->has_shear_results(); }))
    shear = shear_metrics(l.run.rows);
  if (shear)
    if (std::string why = peak_spike_reason(*shear); !why.empty()) invalid.push_back(std::move(why));
  return invalid;
}

// The last step's frame and its stage's snapshot, if not written on the interval or at a stage end.
void write_last_outputs(StepLoop& l) {
  Scene& s = l.s;
  l.moved.sample(s);
  if (l.run.frames.enabled()) l.run.frames.write(s, l.moved.displacements(s));
  const Protocol::Stage stage = current_stage(l.protocols);
  const std::string tag = std::to_string(stage.index) + "_" + std::string(stage.name);
  if (l.set.snapshots && std::find(l.snapshotted.begin(), l.snapshotted.end(), tag) == l.snapshotted.end())
    write_snapshot(s, l.moved, l.run.dir, tag);
}

RunResult finished_result(const StepLoop& l, const nlohmann::ordered_json& j, const std::vector<std::string>& invalid,
                          double wall) {
  RunResult result;
  if (!l.blow_up.empty()) {
    result.exit_code = kExitBlowUp;
    result.message = l.blow_up + "; no results written (failure.json says what happened, the rows are in series.failed.csv)";
    return result;
  }
  std::ostringstream msg;
  msg.precision(4);
  msg << l.set.name << ": " << l.s.step << " steps, " << l.s.grains.size() << " grains, " << l.s.elements.size()
      << " elements, wall " << wall << " s";
  if (j.contains("phi_max_deg")) {
    msg << "; phi_max " << j["phi_max_deg"].get<double>() << " deg";
    if (!j["dilation_at_18"].is_null()) msg << ", dilation at 18% " << 100 * j["dilation_at_18"].get<double>() << " %";
  }
  msg << "; outputs in " << l.run.dir.string();
  if (!invalid.empty()) {
    result.exit_code = kExitInvalid;
    result.message = "INVALID RESULT (summary.json \"valid\": false): " + json_reasons(invalid) + "\n  (" + msg.str() + ")";
    return result;
  }
  result.message = msg.str();
  return result;
}

}  // namespace

RunResult run_scene(LoadedScene& loaded, const RunOptions& opt) {
  Scene& s = loaded.scene;
  const SceneSettings& set = loaded.settings;
  RunState run;
  run.dir = opt.out_dir;
  run.partial = run.dir / ".series.csv.partial";
  run.checkpoint = run.dir / "checkpoint.state";
  // A file-size limit must fail the write (and be reported), not kill the process.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const StateLoadReport loaded_state = prepare_run(loaded, opt, run);
    if (opt.from_state && !opt.quiet && !loaded_state.restored.empty())
      std::fprintf(stderr, "clump2d: --from %s: continuing at step %lld; engines restored: %s; fresh: %s\n",
                   opt.from_state->string().c_str(), static_cast<long long>(s.step),
                   json_reasons(loaded_state.restored).c_str(), json_reasons(loaded_state.fresh).c_str());

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const InterruptHook hook;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t cpu0 = std::clock();
    const long long first_step = s.step;
    Progress progress(s, run.run_start, opt.progress, set.progress_interval, opt.quiet);
    SeriesFile series;
    series.open(run.partial, series_header() + "\n" + run.kept_series);
    SeriesRecorder recorder(series, run.rows);
    // A loaded state has no forces until a step computes them (series_recorder.hpp).
    if (opt.from_state) recorder.hold_first_row(s);
    else if (!opt.resume) recorder.record(s);
    // The VTK output's grain displacements (sampled on fixed steps, so a resumed run's match an
    // uninterrupted run's) and its time series.
    GrainDisplacement moved;
    if (opt.resume && !run.displacement_section.empty()) {
      StateReader r(run.displacement_section, run.checkpoint.string());
      moved.load(r, s);
    } else {
      moved.reset(s);
    }
    if (!opt.resume && run.frames.enabled()) run.frames.write(s, moved.displacements(s));

    const std::vector<const Protocol*> protocols = protocols_of(s);  // their stage ends, each step
    StepLoop loop{s, set, run, series, recorder, moved, progress, hook, protocols, cpu0, t0, {}, {}};
    if (std::optional<RunResult> interrupted = run_steps(loop)) return *interrupted;
    recorder.release_first_row();  // no step was made
    progress.finish();
    series.close();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;

    std::optional<ShearMetrics> shear;
    const std::vector<std::string> invalid = invalid_reasons(loop, shear);
    if (loop.blow_up.empty()) write_last_outputs(loop);
    nlohmann::ordered_json j;
    write_results(loaded, opt, run, invalid, shear, loop.blow_up, wall, cpu, s.step - first_step, j);
    return finished_result(loop, j, invalid, wall);
  } catch (const OutputError& e) {
    RunResult result;
    result.exit_code = kExitOutput;
    result.message = std::string("output failed: ") + e.what() + "; nothing in " + run.dir.string() +
                     " is a result (a checkpoint, if any, lets --resume continue once the disk has room)";
    remove_temporary_files(run.dir);
    return result;
  }
}

}  // namespace clump2d
