#include "io/jobs/simulate.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/plausible_range.h"
#include "core/sim/random.h"
#include "io/audio_file.h"
#include "io/output_file.h"
#include "io/reference_tsv.h"
#include "io/rig_json.h"

namespace metrack::io {

SimulateResult run_simulate(const SimulateOptions& o, const JobContext& job) {
  if (!(o.duration_s > 0.0)) throw Error("--duration must be positive");
  check_range(range::kDurationS, o.duration_s, "--duration");
  if (o.out_dir.empty()) throw Error("--out: no output directory given");
  if (!(o.reference_rate_hz > 0.0)) throw Error("reference rate must be positive");
  sim::Simulator simulator(simulation_config(o));
  const Rig& rig = simulator.rig();
  make_output_folder(o.out_dir);
  SimulateResult result;
  result.rig_path = (std::filesystem::path(o.out_dir) / "rig.json").string();
  result.audio_path = (std::filesystem::path(o.out_dir) / "raw.wav").string();
  result.reference_path = (std::filesystem::path(o.out_dir) / "reference.tsv").string();
  // All three are checked before any is written, and put in place together
  // once complete.
  OutputFile rig_out(result.rig_path, {}, o.force, FileKind::kJson);
  OutputFile audio_out(result.audio_path, {}, o.force, FileKind::kAudio);
  OutputFile reference_out(result.reference_path, {}, o.force, FileKind::kTsv);
  write_text(rig_out, rig_text(rig));

  std::vector<std::string> nodes;
  for (const auto& a : rig.actuators) nodes.push_back(a.name);
  for (const auto& s : rig.sensors) nodes.push_back(s.name);
  ReferenceWriter reference(reference_out.temp_path(), nodes, true);
  AudioWriter audio(audio_out.temp_path(), simulator.channel_count(), rig.sample_rate_hz);

  const SampleIndex total =
      static_cast<SampleIndex>(std::llround(o.duration_s * rig.sample_rate_hz));
  const int chunk = 4800;  // 0.1 s
  std::vector<float> buffer(static_cast<std::size_t>(chunk) * simulator.channel_count());
  sim::Rng reference_rng = sim::Rng(o.seed).fork(0x0e7u);
  const double noise_m = o.reference_noise ? 0.3e-3 : 0.0;
  std::vector<sim::NodePose> act, sen;
  std::vector<Eigen::Vector3d> pos(nodes.size());
  std::vector<Eigen::Quaterniond> quat(nodes.size());
  SampleIndex done = 0;
  std::int64_t reference_row = 0;
  while (done < total) {
    const int n = static_cast<int>(std::min<SampleIndex>(chunk, total - done));
    simulator.render(buffer.data(), n);
    audio.write(buffer.data(), n);
    done += n;
    // Reference rows up to the audio written so far (rows at k / rate).
    const double audio_end_s = static_cast<double>(done) / rig.sample_rate_hz;
    while (true) {
      const double t = static_cast<double>(reference_row) / o.reference_rate_hz;
      if (t > audio_end_s || (done < total && t >= audio_end_s)) break;
      simulator.node_poses(t, act, sen);
      for (std::size_t k = 0; k < act.size(); ++k) {
        pos[k] = act[k].position_m;
        quat[k] = Eigen::Quaterniond(act[k].orientation);
      }
      for (std::size_t k = 0; k < sen.size(); ++k) {
        pos[act.size() + k] = sen[k].position_m;
        quat[act.size() + k] = Eigen::Quaterniond(sen[k].orientation);
      }
      if (noise_m > 0.0)
        for (auto& p : pos)
          p += noise_m * Eigen::Vector3d(reference_rng.normal(), reference_rng.normal(),
                                         reference_rng.normal());
      reference.write(t, pos, quat);
      ++reference_row;
    }
    job.progress(static_cast<double>(done) / total);
    if (job.stop_requested()) {
      result.cancelled = true;  // the OutputFiles remove their temporary files
      return result;
    }
  }
  audio.close();
  reference.close();
  rig_out.commit();
  audio_out.commit();
  reference_out.commit();
  result.frames = done;
  return result;
}

}  // namespace metrack::io
