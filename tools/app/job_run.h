// A job run: its dance as a retargeting request, its scene with the job's
// physics, the check's options, and many jobs checked as a sweep (ginga
// retarget --job, check, sweep, dance, view and bench).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "retarget/pipeline.h"
#include "sim/sim.h"
#include "sim/sweep.h"
#include "tools/app/job.h"

namespace ginga_app {

// A job's dance as a request: a reference dancer is made and analysed here;
// a recording is analysed with the model that fits it (the verdict in the
// request's beat notes).
retarget::RetargetRequest request_of_job(const Job& job);

// The job's scene with its physics options applied (timestep, integrator,
// solver, iterations); tga::InputError for a job without a scene or with
// gains for a joint or actuator the scene does not have. `scene_sha256`:
// the scene's digest as it was loaded, for the check report.
retarget::ModelPtr load_scene(const Job& job, std::string* scene_sha256 = nullptr);
// tga::InputError naming `gains.NAME` for a gain on a joint or actuator
// the scene does not have (it would be ignored).
void require_gains_in_scene(const Job& job, const mjModel* scene);
// The check's options from a job: control rate, gains, and the hardware.yaml
// beside the robot, else beside the job's map (or the map beside the robot).
sim::SimOptions options_of_job(const Job& job);

// Every job retargeted and checked on `threads` threads (0: all cores),
// one mjModel per scene and physics shared by the jobs on it; `progress`
// as sim::run_sweep. Results in the jobs' order, named by `names`.
std::vector<sim::JobResult> run_jobs(const std::vector<Job>& jobs, const std::vector<std::string>& names, int threads,
                                     const sim::SweepProgress& progress);

// The files each of a sweep's jobs (named by `names`) reads, each with its
// SHA-256: the job file, the robot and the scene (each with every file it
// includes or loads), the map (the job's, else beside the robot), the
// hardware.yaml beside the robot or map, the TGA model, the recording and
// the beats. Each file hashed once per call. tga::InputError naming a file the file system refuses.
std::vector<sim::SweepInputs> sweep_job_inputs(const std::vector<Job>& jobs, const std::vector<std::string>& names);
// The whole expanded list of a sweep: each job's name, the digests of its
// inputs and the overrides (resolution, variability, seconds), in order
// (shards of one list agree on it: sim::SweepPart::jobs_sha256).
std::string sweep_jobs_digest(const std::vector<Job>& jobs, const std::vector<sim::SweepInputs>& inputs);

}  // namespace ginga_app
