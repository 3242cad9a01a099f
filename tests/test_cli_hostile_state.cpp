// The hostile-input corpus, part 2 (label cli): state files whose checksum is valid but whose
// fields are not, broken or misplaced state files, and --from / --resume misuse. A real state is
// written by a short run, one field is patched at its offset in the format (state_io.cpp's layout,
// walked here), and the FNV-1a checksum the file ends with is recomputed, so that only the field
// checks can refuse it. Every case: exit 2, the message, fast, and nothing written.
#include "cli_hostile_util.hpp"

#include <sys/stat.h>

#include <cmath>
#include <cstddef>
#include <cstring>
#include <functional>
#include <limits>
#include <map>

#include "core/scene.hpp"

namespace {

using namespace hostile;

// Two discs overlapping each other and a wall by 1e-4 m, so the state holds element pairs, a
// wall and element-wall pairs.
const std::string kScene =
    "[scene]\nsteps = 4\ndt = 1e-6\nallow_initial_overlap = true\noutput_interval = 1\ncheckpoint_interval = 1\n"
    "[[wall]]\npoint = [0.0, -0.0099]\nnormal = [0.0, 1.0]\n"
    "[[grain]]\nelements = [[0.0, 0.0, 0.01]]\n[[grain]]\nelements = [[0.0199, 0.0, 0.01], [0.025, 0.0, 0.005]]\n"
    "[[engine]]\ntype = \"verlet_collider\"\n[[engine]]\ntype = \"linear_spring\"\nkn = 1e7\nks = 1e7\nmu = 0.5\n"
    "[[engine]]\ntype = \"leapfrog\"\n";

std::uint64_t fnv1a(const std::string& d, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(d[i]);
    h *= 1099511628211ull;
  }
  return h;
}

void fix_checksum(std::string& d) {
  const std::uint64_t h = fnv1a(d, d.size() - 8);
  std::memcpy(d.data() + d.size() - 8, &h, 8);
}

// Offsets of the fields the cases patch, walking the layout save_state_file writes.
std::map<std::string, std::size_t> layout(const std::string& d) {
  std::map<std::string, std::size_t> at;
  std::size_t p = 8;  // magic
  auto u64 = [&] {
    std::uint64_t v;
    std::memcpy(&v, d.data() + p, 8);
    p += 8;
    return v;
  };
  auto mark = [&](const std::string& name) { at[name] = p; };
  mark("version");
  u64();
  p += u64();  // scene hash
  mark("time");
  p += 8;
  mark("step");
  p += 8;
  mark("dt");
  p += 8;
  p += 16 + 7 * 8;          // initial domain, ledger
  p += 8 + 8 + 8 + 3 * 32;  // elastic, centred kinetic, periodic flag, three matrices
  for (const char* name : {"grains.x", "grains.y", "grains.theta", "grains.vx", "grains.vy", "grains.omega", "grains.mass",
                           "grains.inertia", "grains.inv_mass", "grains.inv_inertia", "grains.area"}) {
    mark(std::string(name) + ".count");
    const std::uint64_t n = u64();
    mark(name);
    p += 8 * n;
  }
  p += u64();  // blocked (bytes)
  for (const char* name : {"grains.first_element", "grains.element_count", "grains.type", "elements.grain"}) {
    const std::uint64_t n = u64();
    mark(name);
    p += 4 * n;
  }
  for (const char* name : {"elements.ox", "elements.oy", "elements.radius"}) {
    const std::uint64_t n = u64();
    mark(name);
    p += 8 * n;
  }
  mark("walls.count");
  const std::uint64_t nw = u64();
  for (std::uint64_t w = 0; w < nw; ++w) {
    p += u64();  // name
    if (w == 0) mark("walls[0].point");
    p += 48;
  }
  // Pairs field by field (format 5): a, b, image_x, image_y, touching (int32 arrays), normal and
  // shear force (f64 arrays); then the wall pairs' element, wall, touching, forces; then the
  // history slots by name.
  mark("pairs.count");
  std::uint64_t np = 0;
  for (const char* name : {"pairs.a", "pairs.b", "pairs.image_x", "pairs.image_y", "pairs.touching"}) {
    np = u64();
    mark(name);
    p += 4 * np;
  }
  for (const char* name : {"pairs.normal_force", "pairs.shear_force"}) {
    const std::uint64_t n = u64();
    mark(name);
    p += 8 * n;
  }
  std::uint64_t nwp = 0;
  for (const char* name : {"wall_pairs.element", "wall_pairs.wall", "wall_pairs.touching"}) {
    nwp = u64();
    mark(name);
    p += 4 * nwp;
  }
  for (int k = 0; k < 2; ++k) p += 8 * u64();  // wall pairs' forces
  const std::uint64_t slots = u64();
  for (std::uint64_t k = 0; k < slots; ++k) {
    p += u64();       // name
    p += 8 * u64();   // element-pair column
    p += 8 * u64();   // wall-pair column
  }
  mark("engines.count");
  EXPECT_GT(np, 0u) << "the base state must hold element pairs";
  EXPECT_GT(nwp, 0u) << "the base state must hold element-wall pairs";
  return at;
}

template <class T>
void put(std::string& d, std::size_t offset, T v) {
  std::memcpy(d.data() + offset, &v, sizeof v);
}

struct StateCase {
  std::string name, how;
  std::function<void(std::string& data, const std::map<std::string, std::size_t>& at)> patch;  // checksum fixed after
  std::string reason;
};

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<StateCase> state_cases() {
  using At = std::map<std::string, std::size_t>;
  auto f64 = [](const char* field, int index, double v) {
    return [=](std::string& d, const At& at) { put(d, at.at(field) + 8 * index, v); };
  };
  auto i32 = [](const char* field, int index, int v) {
    return [=](std::string& d, const At& at) { put(d, at.at(field) + 4 * index, v); };
  };
  auto u64 = [](const char* field, std::uint64_t v) { return [=](std::string& d, const At& at) { put(d, at.at(field), v); }; };
  return {
      {"state_nan_x", "grains.x[0] = NaN", f64("grains.x", 0, kNaN), "grains.x[0] is not finite"},
      {"state_inf_vx", "grains.vx[1] = inf", f64("grains.vx", 1, std::numeric_limits<double>::infinity()), "grains.vx[1] is not finite"},
      {"state_zero_mass", "grains.mass[0] = 0", f64("grains.mass", 0, 0.0), "grains.mass[0] is not a positive number"},
      {"state_negative_inertia", "grains.inertia[1] = -1", f64("grains.inertia", 1, -1.0), "grains.inertia[1] is not a positive"},
      {"state_negative_radius", "elements.radius[2] = -0.01", f64("elements.radius", 2, -0.01), "elements.radius[2] is not a positive"},
      {"state_nan_time", "time = NaN", f64("time", 0, kNaN), "time is not finite"},
      {"state_negative_step", "step = -1", [](std::string& d, const At& at) { put<std::int64_t>(d, at.at("step"), -1); }, "step is negative"},
      {"state_nan_dt", "dt = NaN", f64("dt", 0, kNaN), "dt is negative or not finite"},
      {"state_array_count_2e18", "the grains.x count = 2^61", u64("grains.x.count", std::uint64_t{1} << 61), "corrupt (array length)"},
      {"state_walls_1e12", "the wall count = 1e12", u64("walls.count", 1000000000000ull), "walls: 1000000000000 walls"},
      {"state_pairs_2e18", "the pair count = 2^61", u64("pairs.count", std::uint64_t{1} << 61), "corrupt (array length)"},
      {"state_element_count_1e9", "grains.element_count[1] = 1e9", i32("grains.element_count", 1, 1000000000), "runs past the 3 elements"},
      {"state_first_element_negative", "grains.first_element[1] = -5", i32("grains.first_element", 1, -5), "do not tile the element list"},
      {"state_element_of_wrong_grain", "elements.grain[0] = 1", i32("elements.grain", 0, 1), "is not its range's grain 0"},
      {"state_pair_self", "pairs[0] joins an element to itself",
       [](std::string& d, const At& at) {
         int a;
         std::memcpy(&a, d.data() + at.at("pairs.a"), 4);
         put(d, at.at("pairs.b"), a);
       },
       "pairs[0] joins elements"},
      {"state_pair_out_of_range", "pairs[0].b = 1000 (3 elements)", i32("pairs.b", 0, 1000), "pairs[0] joins elements"},
      {"state_wall_pair_missing_wall", "wall_pairs[0].wall = 5 (1 wall)", i32("wall_pairs.wall", 0, 5),
       "wall_pairs[0] refers to a missing element or wall"},
      {"state_wall_normal_not_unit", "walls[0].normal = (0, 2)", f64("walls[0].point", 3, 2.0), "walls[0].normal is not a unit vector"},
      {"state_wall_point_nan", "walls[0].point.x = NaN", f64("walls[0].point", 0, kNaN), "walls[0] is not finite"},
      {"state_engines_1e6", "the engine count = 1e6", u64("engines.count", 1000000), "engines: 1000000 engines"},
      {"state_version_3", "format version 3 (checksum valid)", u64("version", 3), "format version 3"},
  };
}

class CliHostileState : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = scratch("state");
    fs::remove_all(work_);
    write_file(work_ / "scene.toml", kScene);
    // A finished run for its end state, and one stopped by SIGTERM at step 2 for a checkpoint.
    const Result a = run_clump2d("run " + quoted(work_ / "scene.toml") + " --out " + quoted(work_ / "base") + " --quiet", work_ / "log_a");
    ASSERT_EQ(a.code, 0) << a.err;
    const Result b = run_clump2d("run " + quoted(work_ / "scene.toml") + " --out " + quoted(work_ / "ckpt") + " --quiet", work_ / "log_b",
                                 "CLUMP2D_TEST_INTERRUPT=term@2");
    ASSERT_EQ(b.code, 143) << b.err;
    ASSERT_TRUE(fs::exists(work_ / "ckpt" / "checkpoint.state"));
  }
  static void TearDownTestSuite() { fs::remove_all(work_); }
  static fs::path state() { return work_ / "base" / "state_0_run.state"; }
  // A copy of the interrupted run's directory, to resume from.
  static fs::path checkpoint_copy(const std::string& name) {
    const fs::path d = work_ / name / "out";
    fs::create_directories(d.parent_path());
    fs::copy(work_ / "ckpt", d, fs::copy_options::recursive);
    return d;
  }
  static std::vector<std::string> listing(const fs::path& d) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string() + ":" + std::to_string(fs::file_size(e.path())));
    std::sort(names.begin(), names.end());
    return names;
  }
  static inline fs::path work_;
  static inline Log log_;
};

TEST_F(CliHostileState, PatchedFieldsWithValidChecksum) {
  const std::string good = slurp(state());
  const auto at = layout(good);
  for (const StateCase& c : state_cases()) {
    std::string d = good;
    c.patch(d, at);
    fix_checksum(d);
    const fs::path dir = work_ / c.name;
    write_file(dir / "patched.state", d);
    const Result r = run_clump2d("run " + quoted(work_ / "scene.toml") + " --from " + quoted(dir / "patched.state") + " --out " +
                                     quoted(dir / "out"),
                                 dir);
    log_.add(c.name, c.how, r);
    check(c.name, r, {2, "", c.reason, dir / "out"});
  }
  log_.summary("patched states");
}

TEST_F(CliHostileState, BrokenOrMisplacedStates) {
  const std::string good = slurp(state());
  struct Case {
    std::string name, how;
    std::function<fs::path(const fs::path& dir)> make;  // returns the --from path
    std::string reason, extra = "";
  };
  const std::vector<Case> cases = {
      {"state_bad_checksum", "one byte flipped, checksum not recomputed",
       [&](const fs::path& d) {
         std::string s = good;
         s[s.size() / 2] ^= 0x5a;
         write_file(d / "s.state", s);
         return d / "s.state";
       },
       "checksum mismatch"},
      {"state_version_5", "a version-5 header and its checksum (another FNV start value): refused by version",
       [&](const fs::path& d) {
         std::string s = good;
         const std::uint64_t v = 5;
         std::memcpy(s.data() + 8, &v, 8);
         std::uint64_t h = 1469598103934665603ull;  // version 5's start value
         for (std::size_t i = 0; i + 8 < s.size(); ++i) h = (h ^ static_cast<unsigned char>(s[i])) * 1099511628211ull;
         std::memcpy(s.data() + s.size() - 8, &h, 8);
         write_file(d / "s.state", s);
         return d / "s.state";
       },
       "format version 5, this clump2d reads version 7 only"},
      {"state_truncated", "the first half of a state",
       [&](const fs::path& d) {
         write_file(d / "s.state", good.substr(0, good.size() / 2));
         return d / "s.state";
       },
       "checksum mismatch"},
      {"state_empty", "an empty file", [&](const fs::path& d) { write_file(d / "s.state", ""); return d / "s.state"; }, "not a clump2d state file"},
      {"state_is_a_scene", "the scene file as --from", [&](const fs::path&) { return work_ / "scene.toml"; }, "not a clump2d state file"},
      {"state_directory", "--from a directory", [&](const fs::path& d) { return d; }, "is a directory"},
      {"state_fifo", "--from a named pipe",
       [&](const fs::path& d) {
         ::mkfifo((d / "s.state").c_str(), 0600);
         return d / "s.state";
       },
       "a named pipe"},
      {"state_missing", "--from a path that does not exist", [&](const fs::path& d) { return d / "nope.state"; }, "does not exist"},
      {"state_5GiB", "a 5 GiB sparse file", [&](const fs::path& d) {
         std::ofstream(d / "s.state") << "";
         fs::resize_file(d / "s.state", std::uintmax_t{5} << 30);
         return d / "s.state";
       },
       "above its limit of 4 GiB"},
      {"state_nan_dry_run", "--dry-run --from a state with NaN x (the dry run ignored --from)",
       [&](const fs::path& d) {
         std::string s = good;
         put(s, layout(s).at("grains.x"), kNaN);
         fix_checksum(s);
         write_file(d / "s.state", s);
         return d / "s.state";
       },
       "grains.x[0] is not finite", " --dry-run"},
  };
  for (const Case& c : cases) {
    const fs::path dir = work_ / c.name;
    fs::create_directories(dir);
    const fs::path from = c.make(dir);
    const Result r = run_clump2d("run " + quoted(work_ / "scene.toml") + " --from " + quoted(from) + " --out " + quoted(dir / "out") + c.extra, dir);
    log_.add(c.name, c.how, r);
    check(c.name, r, {2, "", c.reason, dir / "out"});
  }
}

// --from a zero device made in the case's own directory (mknod c 1 5), never the host's device.
TEST_F(CliHostileState, FromZeroDevice) {
  const fs::path dir = work_ / "state_dev_zero";
  fs::create_directories(dir);
  fs::path from;
  try {
    from = zero_device(dir / "zero");
  } catch (const NodeRefused& refused) {
    GTEST_SKIP() << "state_dev_zero skipped, " << refused.what();
  }
  const Result r = run_clump2d("run " + quoted(work_ / "scene.toml") + " --from " + quoted(from) + " --out " + quoted(dir / "out"), dir);
  log_.add("state_dev_zero", "--from a zero device (c 1 5)", r);
  check("state_dev_zero", r, {2, "", "a character device", dir / "out"});
}

TEST_F(CliHostileState, FromAndResumeMisuse) {
  auto scene = quoted(work_ / "scene.toml");
  {  // --from a state inside --out: the clearing of --out would delete it.
    const fs::path out = checkpoint_copy("from_inside_out");
    fs::copy_file(state(), out / "state_0_run.state");
    const auto before = listing(out);
    const Result r = run_clump2d("run " + scene + " --from " + quoted(out / "state_0_run.state") + " --out " + quoted(out), out.parent_path());
    log_.add("from_inside_out", "--from DIR/state_0_run.state --out DIR (deleted its own input)", r);
    check("from_inside_out", r, {2, "--from", "lies in the output directory"});
    EXPECT_EQ(listing(out), before) << "an input error must leave --out as it was";
  }
  {
    const fs::path dir = work_ / "resume_without_checkpoint";
    const Result r = run_clump2d("run " + scene + " --resume --out " + quoted(dir / "out"), dir);
    log_.add("resume_without_checkpoint", "--resume with an --out that does not exist", r);
    check("resume_without_checkpoint", r, {2, "", "no checkpoint to resume from", dir / "out"});
  }
  {
    const fs::path out = checkpoint_copy("resume_checkpoint_directory");
    fs::remove(out / "checkpoint.state");
    fs::create_directories(out / "checkpoint.state");
    const Result r = run_clump2d("run " + scene + " --resume --out " + quoted(out), out.parent_path());
    log_.add("resume_checkpoint_directory", "--resume where checkpoint.state is a directory", r);
    check("resume_checkpoint_directory", r, {2, "", "is a directory"});
  }
  {
    const fs::path out = checkpoint_copy("resume_other_scene");
    write_file(out.parent_path() / "other.toml", kScene + "# another scene file\n");
    const auto before = listing(out);
    const Result r = run_clump2d("run " + quoted(out.parent_path() / "other.toml") + " --resume --out " + quoted(out), out.parent_path());
    log_.add("resume_other_scene", "--resume a checkpoint written by another scene file", r);
    check("resume_other_scene", r, {2, "", "different scene file"});
    EXPECT_EQ(listing(out), before) << "an input error must leave --out as it was";
  }
  {
    const fs::path out = checkpoint_copy("resume_partial_fifo");
    fs::remove(out / ".series.csv.partial");
    ::mkfifo((out / ".series.csv.partial").c_str(), 0600);
    const Result r = run_clump2d("run " + scene + " --resume --out " + quoted(out), out.parent_path());
    log_.add("resume_partial_fifo", "--resume where the partial series is a named pipe (blocked before)", r);
    check("resume_partial_fifo", r, {2, "", "a named pipe"});
  }
  {
    const fs::path out = checkpoint_copy("resume_checkpoint_nan");
    std::string s = slurp(out / "checkpoint.state");
    put(s, layout(s).at("grains.vy"), kNaN);
    fix_checksum(s);
    write_file(out / "checkpoint.state", s);
    const Result r = run_clump2d("run " + scene + " --resume --out " + quoted(out), out.parent_path());
    log_.add("resume_checkpoint_nan", "--resume a checkpoint with NaN vy, checksum valid", r);
    check("resume_checkpoint_nan", r, {2, "", "grains.vy[0] is not finite"});
  }
  {  // The positive controls: the unpatched state and checkpoint are accepted.
    const fs::path dir = work_ / "from_good_state";
    const Result r = run_clump2d("run " + scene + " --from " + quoted(state()) + " --out " + quoted(dir / "out") + " --quiet", dir);
    log_.add("from_good_state", "--from the unpatched state (control)", r);
    check("from_good_state", r, {0, "", "outputs in"});
    const fs::path out = checkpoint_copy("resume_good");
    const Result q = run_clump2d("run " + scene + " --resume --out " + quoted(out) + " --quiet", out.parent_path());
    log_.add("resume_good", "--resume the unpatched checkpoint (control)", q);
    check("resume_good", q, {0, "", "outputs in"});
  }
  log_.summary("states, --from and --resume");
}

}  // namespace
