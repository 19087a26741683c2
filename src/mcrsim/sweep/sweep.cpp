#include "mcrsim/sweep/sweep.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/format.h>

#include "mcrsim/analysis/comparison_plot.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/anatomy/mesh_export.hpp"
#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/parallel_for.hpp"
#include "mcrsim/sweep/shards.hpp"

extern char** environ;

namespace mcrsim {

namespace {

std::string describe_design(const SweepDesign& d) {
  std::string text;
  for (const SceneOverride& o : d.overrides) text += fmt::format("{}{}={}", text.empty() ? "" : " ", o.path, o.value);
  return text;
}

// A folder-safe rendering of a key path without its first key: instrument.segments[1].length -> segments1.length.
std::string folder_key(const std::string& path) {
  const std::vector<KeyPathStep> steps = parse_key_path(path, "--set");
  std::string text;
  for (std::size_t i = steps.size() > 1 ? 1 : 0; i < steps.size(); ++i) {
    if (steps[i].is_index()) {
      text += std::to_string(steps[i].index);
    } else {
      if (!text.empty()) text += ".";
      text += steps[i].key;
    }
  }
  return text;
}

std::string folder_value(const std::string& value) {
  std::string text;
  for (const char c : value) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
        c == '+' || c == '_') {
      text += c;
    } else if (c == ',') {
      text += '_';
    }
  }
  return text.empty() ? "empty" : text;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c == '\n' ? ' ' : c;
  }
  return quoted + "\"";
}

}  // namespace

SweepParameter parse_sweep_parameter(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set", text, "expected KEY=V1,V2,... (e.g. instrument.segments[1].length=0.014,0.034)");
  }
  SweepParameter p;
  p.path = text.substr(0, eq);
  parse_key_path(p.path, "--set " + text);
  std::string current;
  int depth = 0;
  for (std::size_t i = eq + 1; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ',';
    if (c == '[' || c == '{') ++depth;
    if (c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      const std::size_t first = current.find_first_not_of(' ');
      if (first == std::string::npos) {
        throw InputError(
            "--set", p.path,
            "expected a comma-separated list of values without empty entries, got '" + text.substr(eq + 1) + "'");
      }
      p.values.push_back(current.substr(first, current.find_last_not_of(' ') - first + 1));
      current.clear();
    } else {
      current += c;
    }
  }
  if (depth != 0) throw InputError("--set", p.path, "expected balanced brackets in '" + text.substr(eq + 1) + "'");
  const std::set<std::string> distinct(p.values.begin(), p.values.end());
  if (distinct.size() != p.values.size()) throw InputError("--set", p.path, "expected distinct values");
  return p;
}

std::vector<SweepDesign> sweep_designs(const std::vector<SweepParameter>& parameters) {
  if (parameters.empty()) throw InputError("--set", "", "expected at least one --set KEY=V1,V2,...");
  std::set<std::string> paths;
  for (const SweepParameter& p : parameters) {
    if (!paths.insert(p.path).second) throw InputError("--set", p.path, "expected each key to be swept once");
  }
  std::vector<SweepDesign> designs(1);
  for (const SweepParameter& p : parameters) {
    std::vector<SweepDesign> next;
    for (const SweepDesign& d : designs) {
      for (const std::string& v : p.values) {
        SweepDesign e = d;
        e.overrides.push_back({p.path, v});
        e.folder += fmt::format("{}{}={}", e.folder.empty() ? "" : "+", folder_key(p.path), folder_value(v));
        next.push_back(std::move(e));
      }
    }
    designs = std::move(next);
  }
  std::set<std::string> folders;
  for (const SweepDesign& d : designs) {
    if (!folders.insert(d.folder).second) {
      throw InputError("--set", describe_design(d),
                       "expected values that give distinct folder names ('" + d.folder + "' would hold two designs)");
    }
  }
  return designs;
}

namespace {

// The designs of a sweep, each checked and parsed, and the ones this run (or shard) runs.
struct PreparedSweep {
  std::vector<SweepDesign> designs;
  std::vector<Scene> scenes;
  std::vector<RunPlan> plans;
  std::vector<std::size_t> selected;  // indices into designs, ascending
};

PreparedSweep prepare_sweep(const SweepOptions& options) {
  if (options.jobs < 1) throw InputError("--jobs", "jobs", "expected at least 1 worker thread");
  if (options.shards < 0 || options.shard < 0 || options.shard > options.shards ||
      (options.shards > 0 && options.shard < 1)) {
    throw InputError("--shard", std::to_string(options.shard) + "/" + std::to_string(options.shards),
                     "expected K/N with 1 <= K <= N");
  }
  PreparedSweep p;
  p.designs = sweep_designs(options.parameters);
  // Every design is checked before anything runs: each gets its own Scene (and eMNS) from its own YAML document.
  p.scenes.reserve(p.designs.size());
  for (const SweepDesign& d : p.designs) {
    try {
      p.scenes.push_back(load_scene_with_overrides(options.scene, d.overrides));
      p.plans.push_back(plan_run(p.scenes.back(), options.inputs, options.duration));
    } catch (const InputError& e) {
      throw InputError(e.file(), e.key(), e.expected() + " (in the design " + describe_design(d) + ")");
    }
  }
  for (std::size_t k = 0; k < p.designs.size(); ++k) {
    if (options.shards == 0 || static_cast<int>(k % static_cast<std::size_t>(options.shards)) == options.shard - 1) {
      p.selected.push_back(k);
    }
  }
  return p;
}

// One design's run. A simulation that cannot even start (a SimulationError while it is set up) is a failed
// design like one that stops later.
RunResult run_design(const PreparedSweep& p, std::size_t k, const std::filesystem::path& folder) {
  try {
    return run_scene(p.scenes[k], p.plans[k].inputs, p.plans[k].duration, folder);
  } catch (const SimulationError& e) {
    RunResult failed;
    failed.error = e.what();
    return failed;
  }
}

void put_vector(cluster::Writer& w, const Eigen::Vector3d& v) { w.put(v.x()).put(v.y()).put(v.z()); }
Eigen::Vector3d get_vector(cluster::Reader& r) {
  const double x = r.get<double>();
  const double y = r.get<double>();
  const double z = r.get<double>();
  return {x, y, z};
}

using DesignFiles = std::vector<std::pair<std::string, std::string>>;  // path relative to the folder, bytes

// A design's result as it travels from a rank to rank 0: the RunResult and, from another rank, its files.
cluster::Bytes encode_design(const RunResult& r, const DesignFiles& files) {
  cluster::Writer w;
  w.put_string(r.error).put<std::int64_t>(r.steps).put(r.simulated_time).put(r.wall_time).put(r.steps_per_second);
  put_vector(w, r.tip_position);
  put_vector(w, r.tip_direction);
  w.put(r.tip_path_length).put(r.has_target).put(r.target_reached).put(r.first_reached_time);
  w.put(r.max_contact_force).put(r.max_advancer_force);
  w.put<std::uint64_t>(files.size());
  for (const auto& [name, bytes] : files) w.put_string(name).put_string(bytes);
  return w.take();
}

RunResult decode_design(const cluster::Bytes& bytes, DesignFiles& files) {
  cluster::Reader in(bytes);
  RunResult r;
  r.error = in.get_string();
  r.steps = static_cast<long>(in.get<std::int64_t>());
  r.simulated_time = in.get<double>();
  r.wall_time = in.get<double>();
  r.steps_per_second = in.get<double>();
  r.tip_position = get_vector(in);
  r.tip_direction = get_vector(in);
  r.tip_path_length = in.get<double>();
  r.has_target = in.get<bool>();
  r.target_reached = in.get<bool>();
  r.first_reached_time = in.get<double>();
  r.max_contact_force = in.get<double>();
  r.max_advancer_force = in.get<double>();
  const auto n = in.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name = in.get_string();
    files.emplace_back(std::move(name), in.get_string());
  }
  return r;
}

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs design k in a folder of its own under the temporary directory ($TMPDIR: node-local on a cluster)
// and takes its files with it.
cluster::Bytes run_design_elsewhere(const PreparedSweep& p, std::size_t k) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() / fmt::format("mcrsim-sweep-{}-{}", ::getpid(), k);
  std::error_code ignored;
  fs::remove_all(folder, ignored);
  const RunResult r = run_design(p, k, folder);
  DesignFiles files;
  if (fs::exists(folder)) {
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(folder)) {
      if (e.is_regular_file()) files.emplace_back(fs::relative(e.path(), folder).string(), read_file_bytes(e.path()));
    }
  }
  std::sort(files.begin(), files.end());
  fs::remove_all(folder, ignored);
  return encode_design(r, files);
}

void write_design_files(const std::filesystem::path& folder, const DesignFiles& files) {
  for (const auto& [name, bytes] : files) {
    const std::filesystem::path path = folder / name;
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    std::ofstream out(path, std::ios::binary);
    out << bytes;
    if (!out) throw InputError(path.string(), "", "cannot write the file (is the output folder writable?)");
  }
}

// The table (sweep.csv, or the shard's) and the anatomy the picture draws the designs over.
void write_sweep_outputs(const SweepOptions& options, const PreparedSweep& p, const std::vector<SweepRow>& rows) {
  const Scene& first = p.scenes.front();
  const Eigen::Vector3d base_axis = first.instrument.base.orientation * Eigen::Vector3d::UnitX();
  std::error_code ec;
  std::filesystem::create_directories(options.out, ec);
  if (options.shards > 0) {
    write_sweep_table(options.out / shard_table_name(options.shard, options.shards), options.parameters, rows,
                      base_axis, &p.selected);
  } else {
    write_sweep_table(options.out / "sweep.csv", options.parameters, rows, base_axis);
  }
  if (!first.anatomy.empty() && options.shard <= 1) {
    const anatomy::Anatomy a = anatomy::generate(first.anatomy);
    anatomy::write_centerline_csv(a.centerlines, options.out / "anatomy_centerline.csv");
  }
}

}  // namespace

std::vector<SweepRow> run_sweep(const SweepOptions& options, const SweepProgress& progress) {
  const PreparedSweep p = prepare_sweep(options);
  std::vector<SweepRow> rows(p.selected.size());
  std::mutex mutex;
  std::size_t done = 0;
  parallel_for(p.selected.size(), options.jobs, [&](std::size_t i) {
    const std::size_t k = p.selected[i];
    rows[i].design = p.designs[k];
    rows[i].result = run_design(p, k, options.out / p.designs[k].folder);
    const std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (progress) progress(rows[i], done, rows.size());
  });
  write_sweep_outputs(options, p, rows);
  return rows;
}

std::vector<SweepRow> run_sweep(const cluster::Session& session, const SweepOptions& options,
                                const SweepProgress& progress) {
  if (!session.distributed()) return run_sweep(options, progress);
  // 1. Every rank checks every design; all stop together when one of them finds a bad input.
  std::optional<PreparedSweep> prepared;
  cluster::check_on_all_ranks(session, [&] { prepared = prepare_sweep(options); });
  const PreparedSweep& p = *prepared;

  // 2. The other ranks run designs in temporary folders and send the results with the files.
  std::vector<cluster::Bytes> inputs;
  for (const std::size_t k : p.selected) inputs.push_back(cluster::Writer().put<std::uint64_t>(k).take());
  const auto design_of = [](const cluster::Bytes& input) {
    return static_cast<std::size_t>(cluster::Reader(input).get<std::uint64_t>());
  };
  if (session.rank() != 0) {
    cluster::serve(
        session, [&](const cluster::Bytes& input) { return run_design_elsewhere(p, design_of(input)); }, options.jobs);
    return {};
  }

  // 3. Rank 0 runs its share straight into the output folder and writes the others' files there.
  std::vector<SweepRow> rows(p.selected.size());
  std::size_t done = 0;
  {
    cluster::TaskFarm farm(
        session,
        [&](const cluster::Bytes& input) {
          const std::size_t k = design_of(input);
          return encode_design(run_design(p, k, options.out / p.designs[k].folder), {});
        },
        options.jobs);
    farm.run(inputs, [&](std::size_t i, cluster::Bytes result) {
      const std::size_t k = p.selected[i];
      DesignFiles files;
      rows[i].design = p.designs[k];
      rows[i].result = decode_design(result, files);
      write_design_files(options.out / p.designs[k].folder, files);
      ++done;
      if (progress) progress(rows[i], done, rows.size());
    });
  }
  write_sweep_outputs(options, p, rows);
  return rows;
}

void write_sweep_table(const std::filesystem::path& file, const std::vector<SweepParameter>& parameters,
                       const std::vector<SweepRow>& rows, const Eigen::Vector3d& base_axis,
                       const std::vector<std::size_t>* design_index) {
  std::ofstream out(file);
  if (!out) throw InputError(file.string(), "", "cannot write the file (is the output folder writable?)");
  if (design_index != nullptr) out << "design,";
  for (const SweepParameter& p : parameters) out << csv_field(p.path) << ",";
  out << "status,tip_x,tip_y,tip_z,dir_x,dir_y,dir_z,tip_angle_from_base,tip_path_length,steps,simulated_time,"
         "wall_time,steps_per_second,target_reached,first_reached_time,max_contact_force,max_advancer_force,"
         "folder,error\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SweepRow& row = rows[i];
    if (design_index != nullptr) out << (*design_index)[i] << ",";
    for (const SceneOverride& o : row.design.overrides) out << csv_field(o.value) << ",";
    const RunResult& r = row.result;
    const double angle = std::atan2(r.tip_direction.cross(base_axis).norm(), r.tip_direction.dot(base_axis));
    out << fmt::format("{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{},{:.6f},{:.6f},{:.1f},",
                       r.finished() ? "finished" : "failed", r.tip_position.x(), r.tip_position.y(), r.tip_position.z(),
                       r.tip_direction.x(), r.tip_direction.y(), r.tip_direction.z(), angle, r.tip_path_length, r.steps,
                       r.simulated_time, r.wall_time, r.steps_per_second);
    const bool reached_ever = r.has_target && r.first_reached_time >= 0.0;
    out << (r.has_target ? (r.target_reached ? "true" : "false") : "") << ","
        << (reached_ever ? fmt::format("{:.6f}", r.first_reached_time) : std::string()) << ","
        << fmt::format("{:.9g},{:.9g},", r.max_contact_force, r.max_advancer_force);
    out << csv_field(row.design.folder) << "," << csv_field(r.error) << "\n";
  }
  if (!out) throw InputError(file.string(), "", "cannot write the file (disk full?)");
}

std::string plot_sweep(const std::filesystem::path& out) {
  const char* env = std::getenv("MCRSIM_PLOT_SWEEP_SCRIPT");
  const std::string script = env != nullptr && *env != '\0' ? std::string(env) : std::string(MCRSIM_PLOT_SWEEP_SCRIPT);
  if (!std::filesystem::exists(script)) return "the plotting script " + script + " is missing";
  const std::string python = analysis::plot_python();
  const std::string log = (out / "plot_log.txt").string();

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> args{python, script, out.string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) {
    return "cannot run " + python + " (" + std::strerror(spawn_error) +
           "); install python3-matplotlib to draw sweep.png";
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return std::string("waiting for the plotting script failed: ") + std::strerror(errno);
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return "";
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  if (code == 2) return python + " cannot import matplotlib (install Debian's python3-matplotlib): " + text.str();
  return "the plotting script failed (status " + std::to_string(code) + "): " + text.str();
}

}  // namespace mcrsim
