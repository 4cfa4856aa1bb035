#include "service/daemon/config_enums.h"

#include <array>

namespace lippmann::daemon {

namespace {

using Camera = CameraConfig::Kind;
using Output = OutputConfig::Kind;
using Modeset = OutputConfig::Modeset;
using Backend = RenderConfig::Backend;
using Path = SimulationConfig::Path;
using Jitter = SimulationConfig::Jitter;
using Stamps = drivers::TimestampSource;
using GpuFault = TestConfig::GpuFault;
using Estimator = vision::TipEstimatorParams::Kind;
using SkewModel = vision::ViewMotionParams::Model;

constexpr std::array<Spelling<Camera>, 3> kCameras{
    {{"simulated", Camera::simulated}, {"v4l2", Camera::v4l2}, {"libcamera", Camera::libcamera}}};
constexpr std::array<Spelling<Output>, 3> kOutputs{
    {{"auto", Output::automatic}, {"kms", Output::kms}, {"headless", Output::headless}}};
// "automatic" was output.modeset's spelling before "auto" was everyone's.
constexpr std::array<Spelling<Modeset>, 4> kModesets{{{"auto", Modeset::automatic},
                                                      {"atomic", Modeset::atomic},
                                                      {"legacy", Modeset::legacy},
                                                      {"automatic", Modeset::automatic, true}}};
constexpr std::array<Spelling<Backend>, 3> kBackends{
    {{"auto", Backend::automatic}, {"cpu", Backend::cpu}, {"gpu", Backend::gpu}}};
constexpr std::array<Spelling<Path>, 4> kPaths{
    {{"circle", Path::circle}, {"still", Path::still}, {"reach", Path::reach}, {"tremor", Path::tremor}}};
constexpr std::array<Spelling<Jitter>, 2> kJitters{{{"gaussian", Jitter::gaussian}, {"uniform", Jitter::uniform}}};
// A simulated driver says what its stamps mark; "unknown" is no driver's to simulate.
constexpr std::array<Spelling<Stamps>, 2> kStamps{
    {{"start_of_exposure", Stamps::start_of_exposure}, {"end_of_frame", Stamps::end_of_frame}}};
constexpr std::array<Spelling<Estimator>, 4> kEstimators{{{"gated", Estimator::gated},
                                                          {"kalman", Estimator::kalman},
                                                          {"one_euro_predict", Estimator::one_euro_predict},
                                                          {"one_euro", Estimator::one_euro}}};
constexpr std::array<Spelling<SkewModel>, 3> kSkewModels{
    {{"velocity", SkewModel::velocity}, {"acceleration", SkewModel::acceleration}, {"off", SkewModel::off}}};
constexpr std::array<Spelling<GpuFault>, 4> kGpuFaults{
    {{"none", GpuFault::none}, {"context", GpuFault::context}, {"draw", GpuFault::draw}, {"crash", GpuFault::crash}}};

}  // namespace

std::span<const Spelling<Camera>> spellings(Camera /*tag*/) {
  return kCameras;
}
std::span<const Spelling<Output>> spellings(Output /*tag*/) {
  return kOutputs;
}
std::span<const Spelling<Modeset>> spellings(Modeset /*tag*/) {
  return kModesets;
}
std::span<const Spelling<Backend>> spellings(Backend /*tag*/) {
  return kBackends;
}
std::span<const Spelling<Path>> spellings(Path /*tag*/) {
  return kPaths;
}
std::span<const Spelling<Estimator>> spellings(Estimator /*tag*/) {
  return kEstimators;
}
std::span<const Spelling<SkewModel>> spellings(SkewModel /*tag*/) {
  return kSkewModels;
}
std::span<const Spelling<Jitter>> spellings(Jitter /*tag*/) {
  return kJitters;
}
std::span<const Spelling<Stamps>> spellings(Stamps /*tag*/) {
  return kStamps;
}
std::span<const Spelling<GpuFault>> spellings(GpuFault /*tag*/) {
  return kGpuFaults;
}

std::string to_string(Camera k) {
  return std::string(spelling_of(k));
}
std::string to_string(Output k) {
  return std::string(spelling_of(k));
}
std::string to_string(Modeset m) {
  return std::string(spelling_of(m));
}
std::string to_string(Backend b) {
  return std::string(spelling_of(b));
}
std::string to_string(Path p) {
  return std::string(spelling_of(p));
}
std::string to_string(Jitter j) {
  return std::string(spelling_of(j));
}
std::string to_string(GpuFault f) {
  return std::string(spelling_of(f));
}

}  // namespace lippmann::daemon
