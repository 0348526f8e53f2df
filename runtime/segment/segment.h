// Segmenting a chosen object's spatio-temporal object (STO, thesis 2.2.3 and
// 3.2.4; issue 18) in a clip from a fixed camera: a mask volume that
// follows it through the frames where it is visible.
//
// The method ("difference", the first of issue 18's):
//   1. the clean plate: the per-pixel temporal median (segment/clean_plate.h);
//   2. per frame, the foreground: pixels whose largest channel difference
//      from the plate (scaled by the frame's exposure against the plate's:
//      the median ratio) exceeds `threshold`, opened (3x3) and closed (5x5)
//      with OpenCV's morphology; with shadows_are_background (default), less cast
//      shadows in colour clips: the plate darkened evenly in every channel
//      (to 0.3..0.99 of it; or lightened to 1.05..1.8: thrown light) with
//      no texture of its own (a plain grey object in front of a white wall
//      passes that test too: turn it off);
//   3. at the seeds' frame, the foreground's 8-connected components
//      (cv::connectedComponents) that a positive seed touches and no
//      negative seed does are the object;
//   4. (each frame's mask has its holes filled: an object is solid where
//      its colours match the background's)
//      from there forwards and backwards, frame by frame, the components
//      that touch the previous frame's mask grown by `link_radius` pixels:
//      specks under a fiftieth of the object's largest piece (at most 64
//      pixels) are left out; the tube ends (every further frame empty)
//      where none does, or where what does is under an eighth of the last
//      frame's area (a change the object left beside its place): the
//      object was occluded or left the frame, so the tube never jumps to
//      an object elsewhere;
//   5. once more with the plate taken where the first pass's mask leaves
//      each pixel free (a slow object otherwise stays in its own plate);
//   6. colour clips (refine): each frame's mask refined by OpenCV's GrabCut
//      in a 12-pixel band round its edge, from the object's and the
//      background's colour models (a glow or a shadow the difference took
//      in goes back to the background), holes filled again.
// A moving camera (estimated, segment/camera_motion.h, or told) takes the
// plate per frame instead (segment/local_plate.h): the nearest frames
// brought onto it by their homographies, their median: first 15 of every
// other frame, then 7 where the first pass's mask leaves the point free.
// It fails where the object touches another moving object (they merge),
// and where it stays still at a place for most of the plate's frames (its
// seed then touches nothing that moves): give the first plate's frames
// (SegmentOptions::plate_first/end, frames where it is absent) then.
#pragma once

#include <cstdint>
#include <vector>

#include "core/memory_budget.h"
#include "core/result.h"
#include "segment/camera_motion.h"
#include "segment/seeds.h"
#include "stv/volume.h"

namespace stfx {

struct SegmentOptions {
  int threshold = 25;                    // levels of the largest channel difference
  int link_radius = 4;                   // pixels a frame's mask grows to reach the next
  CameraKind camera = CameraKind::Auto;  // Auto: estimated, fixed when it does not move
  bool shadows_are_background = true;    // colour clips: cast shadows are not the object (see above)
  bool refine = true;                    // colour clips: GrabCut each frame's edges
  // Frames [plate_first, plate_end) the first plate is the median of (a
  // fixed camera's clean plate: frames without the object, for an object
  // that stays still for most of the clip); plate_end 0: every frame.
  int plate_first = 0;
  int plate_end = 0;
  int threads = 1;
};

struct ObjectMask {
  int width = 0;
  int height = 0;
  int depth = 0;
  std::vector<std::uint8_t> voxels;  // 255 object, 0 not; frames of rows, time order
  int first = -1;                    // the tube's frames [first, last]; -1: empty
  int last = -1;
  bool camera_moved = false;  // segmented with a moving camera's plates

  [[nodiscard]] const std::uint8_t* frame(int t) const {
    return voxels.data() + static_cast<std::size_t>(t) * static_cast<std::size_t>(width) * height;
  }
};

// The seeds are checked first (check_seeds); all positive seeds must be at
// one frame. A seed that touches no foreground is BadInput naming it
// ("... touches nothing that moves: the frame matches the background
// there"). The mask's bytes are claimed from `budget`.
Result<ObjectMask> segment_object(const VolumeView& volume, const std::vector<Seed>& seeds,
                                  const SegmentOptions& options, MemoryBudget& budget);

}  // namespace stfx
