/// \file
/// Digests of the samples every built-in scene records, to prove that a change to a scene's code
/// leaves its samples bit-identical:
///   scene_digest [--write FILE | --baseline FILE]
/// records each configuration of the list below (every scene, every scenario, a shortened
/// duration, and the options that take other code paths) and prints one line per configuration
///   LABEL SAMPLES DIGEST
/// where DIGEST is a 64-bit FNV-1a hash over the bytes of every double of every sample (time,
/// r, h, inertias, commanded accelerations, twist, truths, references, pose, signals) and the
/// sizes of every matrix. `--write` stores the lines, `--baseline` compares with stored lines
/// and exits 1 naming each configuration that differs.

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "framework/core/error.hpp"
#include "framework/params.hpp"
#include "framework/scene.hpp"

namespace {

/// 64-bit FNV-1a over raw bytes.
class Fnv1a {
 public:
  void Bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) {
      hash_ ^= p[k];
      hash_ *= 1099511628211ULL;
    }
  }
  void Double(double v) { Bytes(&v, sizeof v); }
  void Int(std::int64_t v) { Bytes(&v, sizeof v); }
  template <class M>
  void Matrix(const Eigen::DenseBase<M>& m) {
    Int(m.rows());
    Int(m.cols());
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i) Double(m(i, j));
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ULL;
};

void HashSample(const wb::Sample& s, Fnv1a* h) {
  const wb::Problem& p = s.problem;
  h->Double(s.time_s);
  h->Matrix(p.r);
  h->Matrix(p.h);
  h->Matrix(p.mass);
  h->Matrix(p.rotational_inertia);
  h->Matrix(p.commanded_acceleration);
  h->Int(p.has_twist ? 1 : 0);
  h->Matrix(p.linear_velocity);
  h->Matrix(p.angular_velocity);
  h->Double(s.F_I_truth);
  h->Double(s.T_I_truth);
  h->Matrix(s.h_I_truth);
  h->Double(s.F_I_reference);
  h->Double(s.T_I_reference);
  h->Matrix(s.h_I_reference);
  h->Matrix(s.object_position);
  h->Double(s.object_heading_rad);
  h->Int(static_cast<std::int64_t>(s.signals.size()));
  for (double v : s.signals) h->Double(v);
}

/// One recorded configuration: a scene, its parameter overrides (`key=value`) and the seed.
struct Config {
  std::string label;
  std::string scene;
  std::vector<std::string> sets;
  std::uint64_t seed = 1;
  std::int64_t stop_after = 0;  ///< the sink returns false on this sample (0: never)
};

/// Every scene and scenario with a shortened duration (the whole list records in about a
/// second in Release), plus the options that take other branches of a scene's code.
std::vector<Config> Configs() {
  return {
      {"walker_turning",
       "walker",
       {"scenario=turning", "duration_s=1.5", "ramp_s=0.5", "turn_start_s=0.3",
        "turn_duration_s=1"}},
      {"walker_obstacle", "walker", {"scenario=obstacle", "duration_s=1.5"}},
      {"walker_obstacle_s5",
       "walker",
       {"scenario=obstacle", "duration_s=0.5", "sample_period_s=0.005"}},
      {"beam", "beam", {"duration_s=1"}},
      {"beam_injected", "beam", {"duration_s=1", "squeeze_N=2", "opposing_torque_Nm=0.5"}},
      {"grasp_symmetric", "grasp", {"scenario=symmetric", "duration_s=0.5"}},
      {"grasp_asymmetric", "grasp", {"scenario=asymmetric", "duration_s=0.5"}},
      {"grasp_command", "grasp", {"scenario=symmetric", "duration_s=0.5", "sensor=command"}},
      {"grasp_weighted",
       "grasp",
       {"scenario=symmetric", "fingers=5", "duration_s=0.5", "load_rule=weighted"}},
      {"grasp_leader",
       "grasp",
       {"scenario=symmetric", "fingers=4", "duration_s=0.5", "load_rule=leader"}},
      {"arms_g1", "cooperative_arms", {"scenario=g1", "duration_s=1"}},
      {"arms_g2", "cooperative_arms", {"scenario=g2", "duration_s=1"}},
      {"arms_g3", "cooperative_arms", {"scenario=g3", "duration_s=1"}},
      {"ur5_g1", "ur5_plate", {"scenario=g1", "duration_s=0.3"}},
      {"ur5_g2", "ur5_plate", {"scenario=g2", "duration_s=0.3"}},
      {"ur5_g3", "ur5_plate", {"scenario=g3", "duration_s=0.3"}},
      {"ur5_demand_held",
       "ur5_plate",
       {"scenario=g2", "duration_s=0.3", "internal_demand_N=5", "control_period_s=0.002",
        "torque_limits=ur5"},
       7},
      {"random_general", "random", {"scenario=general"}, 3},
      {"random_aligned", "random", {"scenario=aligned"}, 3},
      {"random_internal", "random", {"scenario=internal"}, 3},
      {"snapshots_all", "snapshots", {"scenario=all"}},
      // A sink that stops the recording early: the count returned and the samples up to it.
      {"walker_stop", "walker", {"scenario=obstacle", "duration_s=1"}, 1, 7},
      {"ur5_stop", "ur5_plate", {"scenario=g1", "duration_s=0.1"}, 1, 3},
      {"snapshots_stop", "snapshots", {"scenario=all"}, 1, 2},
  };
}

/// Records `c` and returns "LABEL SAMPLES DIGEST".
std::string Digest(const Config& c) {
  const wb::SceneEntry* entry = wb::FindScene(wb::BuiltinScenes(), c.scene);
  if (entry == nullptr) throw wb::InputError("no scene '" + c.scene + "'");
  wb::ParamValues values;
  for (const std::string& kv : c.sets) {
    const auto [key, value] = wb::SplitAssignment(kv);
    values[key] = wb::ParseCommandLineValue(value);
  }
  auto scene = entry->create(values, "");
  Fnv1a hash;
  std::int64_t seen = 0;
  const std::int64_t delivered = scene->Record(c.seed, [&](const wb::Sample& s) {
    HashSample(s, &hash);
    ++seen;
    return c.stop_after == 0 || seen < c.stop_after;
  });
  hash.Int(delivered);
  char line[256];
  std::snprintf(line, sizeof line, "%s %lld %016llx", c.label.c_str(), static_cast<long long>(seen),
                static_cast<unsigned long long>(hash.value()));
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  std::string write_path, baseline_path;
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--write") == 0 && k + 1 < argc) {
      write_path = argv[++k];
    } else if (std::strcmp(argv[k], "--baseline") == 0 && k + 1 < argc) {
      baseline_path = argv[++k];
    } else {
      std::fprintf(stderr, "usage: scene_digest [--write FILE | --baseline FILE]\n");
      return 2;
    }
  }
  std::vector<std::string> lines;
  try {
    for (const Config& c : Configs()) {
      lines.push_back(Digest(c));
      std::printf("%s\n", lines.back().c_str());
    }
  } catch (const wb::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  if (!write_path.empty()) {
    std::ofstream out(write_path);
    out << "# scene_digest: LABEL SAMPLES DIGEST (see tests/regression/scene_digest.cpp)\n";
    for (const std::string& l : lines) out << l << "\n";
    if (!out) {
      std::fprintf(stderr, "cannot write '%s'\n", write_path.c_str());
      return 3;
    }
  }
  if (baseline_path.empty()) return 0;
  std::ifstream in(baseline_path);
  if (!in) {
    std::fprintf(stderr, "cannot read '%s'\n", baseline_path.c_str());
    return 2;
  }
  std::map<std::string, std::string> stored;
  for (std::string l; std::getline(in, l);) {
    if (l.empty() || l[0] == '#') continue;
    stored[l.substr(0, l.find(' '))] = l;
  }
  int differ = 0;
  for (const std::string& l : lines) {
    const std::string label = l.substr(0, l.find(' '));
    const auto it = stored.find(label);
    if (it == stored.end()) {
      std::fprintf(stderr, "%s: not in the baseline\n", label.c_str());
      ++differ;
    } else if (it->second != l) {
      std::fprintf(stderr, "%s: recorded '%s', baseline '%s'\n", label.c_str(), l.c_str(),
                   it->second.c_str());
      ++differ;
    }
    if (it != stored.end()) stored.erase(it);
  }
  for (const auto& [label, l] : stored) {
    std::fprintf(stderr, "%s: in the baseline but not recorded\n", label.c_str());
    ++differ;
  }
  if (differ > 0) {
    std::fprintf(stderr, "%d configuration(s) differ from the baseline\n", differ);
    return 1;
  }
  std::printf("all %zu configurations match the baseline\n", lines.size());
  return 0;
}
