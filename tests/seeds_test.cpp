// Seeds that choose an object (segment/seeds.h): boxes and points at a
// frame, positive and negative; every malformed or misplaced one is one
// BadInput line naming the option, its text and the problem.
#include <gtest/gtest.h>

#include "segment/seeds.h"

namespace stfx {
namespace {

constexpr SeedClip kClip{320, 180, 40};

TEST(Seeds, BoxesAndPointsParse) {
  auto box = parse_seed("--box", "10,20,40,30@7");
  ASSERT_TRUE(box) << box.error().message;
  EXPECT_EQ(box->kind, Seed::Kind::Box);
  EXPECT_TRUE(box->positive);
  EXPECT_EQ(box->x, 10);
  EXPECT_EQ(box->y, 20);
  EXPECT_EQ(box->width, 40);
  EXPECT_EQ(box->height, 30);
  EXPECT_EQ(box->frame, 7);
  auto point = parse_seed("--exclude-point", "319,179@39");
  ASSERT_TRUE(point) << point.error().message;
  EXPECT_EQ(point->kind, Seed::Kind::Point);
  EXPECT_FALSE(point->positive);
  EXPECT_EQ(point->x, 319);
  EXPECT_EQ(point->width, 1);
  EXPECT_EQ(point->frame, 39);
  EXPECT_TRUE(check_seeds({*box, *point}, kClip));
  auto excluded = parse_seed("--exclude-box", "0,0,5,5@0");
  ASSERT_TRUE(excluded);
  EXPECT_FALSE(excluded->positive);
  EXPECT_EQ(excluded->kind, Seed::Kind::Box);
}

TEST(Seeds, MalformedSeedsAreOneLineEach) {
  const struct {
    const char* option;
    const char* text;
    const char* problem;
  } cases[] = {
      {"--box", "10,20,40@7", "expected x,y,w,h@t"},
      {"--box", "10,20,40,30", "expected x,y,w,h@t"},
      {"--box", "10,20,40,30@7@8", "expected x,y,w,h@t"},
      {"--box", "10,,40,30@7", "expected x,y,w,h@t"},
      {"--box", "1.5,20,40,30@7", "expected x,y,w,h@t"},
      {"--point", "10,20,30@1", "expected x,y@t"},
      {"--point", "a,b@c", "expected x,y@t"},
      {"--point", "", "expected x,y@t"},
      {"--point", "-3,4@1", "coordinates must be 0 or more"},
      {"--point", "3,4@-1", "the frame must be 0 or more"},
      {"--point", "99999999999,4@1", "99999999999 is too large for a pixel"},
      {"--point", "1,4@99999999999", "99999999999 is too large for a frame"},
      {"--box", "1,2,0,5@1", "width and height must be at least 1"},
  };
  for (const auto& c : cases) {
    auto seed = parse_seed(c.option, c.text);
    ASSERT_FALSE(seed) << c.option << " " << c.text;
    EXPECT_EQ(seed.error().kind, ErrorKind::BadInput);
    const std::string& message = seed.error().message;
    EXPECT_EQ(message.rfind(std::string(c.option) + " '" + c.text + "': ", 0), 0U) << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// Whatever the text holds, the message stays one line: control characters
// are quoted escaped.
TEST(Seeds, ControlCharactersInTheTextAreEscapedInTheMessage) {
  auto seed = parse_seed("--point", std::string("1,2\n@3\x01"));
  ASSERT_FALSE(seed);
  EXPECT_EQ(seed.error().message.rfind("--point '1,2\\n@3\\x01': expected x,y@t", 0), 0U) << seed.error().message;
  EXPECT_EQ(seed.error().message.find('\n'), std::string::npos);
}

// The bad seeds: outside the frame, at a frame past the end; and a
// command with only negative seeds chose nothing.
TEST(Seeds, SeedsOutsideTheFrameOrPastTheEndAreRefused) {
  const auto problem = [](const char* option, const char* text) {
    auto seed = parse_seed(option, text);
    EXPECT_TRUE(seed) << text;
    if (!seed) return std::string();
    auto checked = check_seed(*seed, kClip);
    return checked ? std::string() : checked.error().message;
  };
  EXPECT_EQ(problem("--box", "280,150,40,30@0"), "");  // exactly inside
  EXPECT_EQ(problem("--box", "281,150,40,30@0"), "--box '281,150,40,30@0': the box reaches outside the 320x180 frame");
  EXPECT_EQ(problem("--point", "320,10@0"), "--point '320,10@0': the point lies outside the 320x180 frame");
  EXPECT_EQ(problem("--point", "10,10@40"),
            "--point '10,10@40': frame 40 is past the end (the clip has 40 frames, 0..39)");
  EXPECT_EQ(problem("--box", "2147483647,1,2147483647,1@0"),
            "--box '2147483647,1,2147483647,1@0': the box reaches outside the 320x180 frame");
  auto only_negative = parse_seed("--exclude-box", "0,0,10,10@0");
  ASSERT_TRUE(only_negative);
  auto none = check_seeds({*only_negative}, kClip);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no object chosen"), std::string::npos);
  EXPECT_FALSE(check_seeds({}, kClip));
}

TEST(Seeds, ASeedsFileReadsBackWhatItWrote) {
  std::vector<Seed> seeds;
  for (const auto& [option, text] : std::vector<std::pair<std::string, std::string>>{{"--box", "1,2,3,4@5"},
                                                                                     {"--point", "6,7@8"},
                                                                                     {"--exclude-box", "9,10,11,12@13"},
                                                                                     {"--exclude-point", "0,0@0"}}) {
    auto seed = parse_seed(option, text);
    ASSERT_TRUE(seed) << seed.error().message;
    seeds.push_back(*seed);
  }
  const std::string text = seeds_file_text(seeds);
  EXPECT_NE(text.find("--box 1,2,3,4@5\n--point 6,7@8\n--exclude-box 9,10,11,12@13\n--exclude-point 0,0@0\n"),
            std::string::npos)
      << text;
  auto again = parse_seeds_file("x.seeds", text);
  ASSERT_TRUE(again) << again.error().message;
  ASSERT_EQ(again->size(), seeds.size());
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    EXPECT_EQ((*again)[k].kind, seeds[k].kind);
    EXPECT_EQ((*again)[k].positive, seeds[k].positive);
    EXPECT_EQ((*again)[k].x, seeds[k].x);
    EXPECT_EQ((*again)[k].y, seeds[k].y);
    EXPECT_EQ((*again)[k].width, seeds[k].width);
    EXPECT_EQ((*again)[k].height, seeds[k].height);
    EXPECT_EQ((*again)[k].frame, seeds[k].frame);
  }
}

TEST(Seeds, ABadSeedsFileLineNamesTheFileAndTheLine) {
  auto error_of = [](const std::string& text) {
    auto parsed = parse_seeds_file("s.seeds", text);
    return parsed ? std::string("accepted") : parsed.error().message;
  };
  EXPECT_EQ(error_of("--box 1,1,2,2@0\n\n--point 1@2\n"),
            "s.seeds:3: --point '1@2': expected x,y@t (integers: a pixel and a frame)");
  EXPECT_EQ(error_of("--box\n"), "s.seeds:1: --box '': expected x,y,w,h@t (integers: pixels and a frame)");
  EXPECT_EQ(error_of("--boxes 1,1,2,2@0\n"),
            "s.seeds:1: '--boxes' is not a seed (expected --box, --point, --exclude-box or --exclude-point and its "
            "text)");
  EXPECT_EQ(
      error_of("\x01\n"),
      "s.seeds:1: '\\x01' is not a seed (expected --box, --point, --exclude-box or --exclude-point and its text)");
  EXPECT_EQ(error_of("# nothing\n   \n"), "accepted");
}

}  // namespace
}  // namespace stfx
