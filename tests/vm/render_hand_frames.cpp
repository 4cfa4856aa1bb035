// lippmann_vm_render_hand: renders the synthetic stereo hand (vision/) on the
// host before the VM boots, since ray tracing it under emulation would take
// minutes. Writes OUTDIR/left_K.yuyv, right_K.yuyv (640x480 YUYV) and
// OUTDIR/truth.txt ("K x_mm y_mm z_mm": the exact fingertip of pose K), and
// OUTDIR/room_left.yuyv, room_right.yuyv (the same room without the hand).
// Usage: lippmann_vm_render_hand OUTDIR POSES

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "synth/hand.h"
#include "vision/image.h"

int main(int argc, char** argv) {
  using namespace lippmann::vision;
  namespace synth = lippmann::synth;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUTDIR POSES\n", argv[0]);  // NOLINT(cert-err33-c): exits 2 anyway
    return 2;
  }
  const std::string dir = argv[1];
  const int poses = static_cast<int>(std::strtol(argv[2], nullptr, 10));
  Rig rig;  // the default convergent rig: the guest's tracker uses the same
  std::ofstream truth(dir + "/truth.txt");
  for (int k = 0; k < poses; ++k) {
    synth::HandPose pose;
    pose.arm = true;
    pose.tip_mm = {20.0 + 8.0 * k, 450.0 - 5.0 * k, 40.0 + 3.0 * k};  // a short path toward the display
    const synth::StereoFrame f = synth::render_stereo(rig, pose, {});
    for (int side = 0; side < 2; ++side) {
      const YuyvImage y = bgr_to_yuyv(f.image[static_cast<std::size_t>(side)].view());
      std::ofstream out(dir + (side == 0 ? "/left_" : "/right_") + std::to_string(k) + ".yuyv", std::ios::binary);
      out.write(reinterpret_cast<const char*>(y.pixels.data()), static_cast<std::streamsize>(y.pixels.size()));
    }
    truth << k << " " << f.tip_mm.x << " " << f.tip_mm.y << " " << f.tip_mm.z << "\n";
  }
  // The room with nobody in it (room_left.yuyv, room_right.yuyv): the daemon
  // test shows it first, as an appliance boots in front of an empty room.
  synth::HandPose none;
  none.present = false;
  const synth::StereoFrame room = synth::render_stereo(rig, none, {});
  for (int side = 0; side < 2; ++side) {
    const YuyvImage y = bgr_to_yuyv(room.image[static_cast<std::size_t>(side)].view());
    std::ofstream out(dir + (side == 0 ? "/room_left.yuyv" : "/room_right.yuyv"), std::ios::binary);
    out.write(reinterpret_cast<const char*>(y.pixels.data()), static_cast<std::streamsize>(y.pixels.size()));
    if (!out.good()) return 1;
  }
  return truth.good() ? 0 : 1;
}
