#include "mcrsim/sim/sweep.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "mcrsim/analysis/comparison_plot.hpp"
#include "mcrsim/core/error.hpp"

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
        throw InputError("--set", p.path, "expected a comma-separated list of values without empty entries, got '" +
                                              text.substr(eq + 1) + "'");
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
      throw InputError("--set", describe_design(d), "expected values that give distinct folder names ('" + d.folder +
                                                        "' would hold two designs)");
    }
  }
  return designs;
}

std::vector<SweepRow> run_sweep(const SweepOptions& options, const SweepProgress& progress) {
  if (options.jobs < 1) throw InputError("--jobs", "jobs", "expected at least 1 worker thread");
  const std::vector<SweepDesign> designs = sweep_designs(options.parameters);

  // 1. Check every design before anything runs: each gets its own Scene (and eMNS) from its own YAML document.
  std::vector<Scene> scenes;
  std::vector<RunPlan> plans;
  scenes.reserve(designs.size());
  for (const SweepDesign& d : designs) {
    try {
      scenes.push_back(load_scene_with_overrides(options.scene, d.overrides));
      plans.push_back(plan_run(scenes.back(), options.inputs, options.duration));
    } catch (const InputError& e) {
      throw InputError(e.file(), e.key(), e.expected() + " (in the design " + describe_design(d) + ")");
    }
  }

  // 2. Independent runs pulled by the workers in design order; results land in their own slots.
  std::vector<SweepRow> rows(designs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::size_t done = 0;
  std::exception_ptr failure;
  const auto worker = [&] {
    while (!stop) {
      const std::size_t i = next++;
      if (i >= designs.size()) return;
      try {
        rows[i].design = designs[i];
        rows[i].result = run_scene(scenes[i], plans[i].inputs, plans[i].duration, options.out / designs[i].folder);
        const std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) progress(rows[i], done, designs.size());
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        stop = true;
      }
    }
  };
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(options.jobs), designs.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  // 3. The comparison table.
  const Eigen::Vector3d base_axis = scenes.front().instrument.base.orientation * Eigen::Vector3d::UnitX();
  write_sweep_table(options.out / "sweep.csv", options.parameters, rows, base_axis);
  return rows;
}

void write_sweep_table(const std::filesystem::path& file, const std::vector<SweepParameter>& parameters,
                       const std::vector<SweepRow>& rows, const Eigen::Vector3d& base_axis) {
  std::ofstream out(file);
  if (!out) throw InputError(file.string(), "", "cannot write the file (is the output folder writable?)");
  for (const SweepParameter& p : parameters) out << csv_field(p.path) << ",";
  out << "status,tip_x,tip_y,tip_z,dir_x,dir_y,dir_z,tip_angle_from_base,tip_path_length,steps,simulated_time,"
         "wall_time,steps_per_second,folder,error\n";
  for (const SweepRow& row : rows) {
    for (const SceneOverride& o : row.design.overrides) out << csv_field(o.value) << ",";
    const RunResult& r = row.result;
    const double angle = std::atan2(r.tip_direction.cross(base_axis).norm(), r.tip_direction.dot(base_axis));
    out << fmt::format("{},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{},{:.6f},{:.6f},{:.1f},",
                       r.finished() ? "finished" : "failed", r.tip_position.x(), r.tip_position.y(),
                       r.tip_position.z(), r.tip_direction.x(), r.tip_direction.y(), r.tip_direction.z(), angle,
                       r.tip_path_length, r.steps, r.simulated_time, r.wall_time, r.steps_per_second)
        << csv_field(row.design.folder) << "," << csv_field(r.error) << "\n";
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
    return "cannot run " + python + " (" + std::strerror(spawn_error) + "); install python3-matplotlib to draw sweep.png";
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
