#include "segment/object_effect.h"

#include <charconv>
#include <cmath>
#include <system_error>

#include "segment/seeds.h"

namespace stfx {
namespace {

bool parse_int(std::string_view text, int& value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size() && !text.empty();
}

bool parse_double(std::string_view text, double& value) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size() && !text.empty() && std::isfinite(value);
}

bool in_span(const ObjectSpan& span, int t) {
  return span.first >= 0 && t >= span.first && t <= span.last;
}

}  // namespace

Result<ObjectEffect> parse_object_effect(const std::string& text) {
  ObjectEffect effect;
  effect.text = "--object-effect '" + escape_for_message(text) + "'";
  const auto fail = [&](const std::string& problem) { return bad_input(effect.text + ": " + problem); };
  const std::string_view all(text);
  const auto after = [&](std::string_view prefix) { return all.substr(prefix.size()); };
  if (all == "remove") {
    effect.kind = ObjectEffect::Kind::Remove;
  } else if (all == "reverse") {
    effect.kind = ObjectEffect::Kind::Reverse;
  } else if (all.starts_with("standstill@")) {
    effect.kind = ObjectEffect::Kind::Standstill;
    if (!parse_int(after("standstill@"), effect.frame) || effect.frame < 0) {
      return fail("expected standstill@T, T a frame number (0 or more)");
    }
  } else if (all.starts_with("speed:")) {
    effect.kind = ObjectEffect::Kind::Speed;
    if (!parse_double(after("speed:"), effect.speed) || !(effect.speed > 0 && effect.speed <= 64)) {
      return fail("expected speed:K, K a number in (0, 64] (2: twice as fast, 0.5: half)");
    }
  } else if (all.starts_with("echo:")) {
    effect.kind = ObjectEffect::Kind::Echo;
    const std::string_view numbers = after("echo:");
    const auto comma = numbers.find(',');
    if (comma == std::string_view::npos || !parse_int(numbers.substr(0, comma), effect.copies) ||
        !parse_int(numbers.substr(comma + 1), effect.spacing)) {
      return fail("expected echo:K,D (K copies, D frames apart; integers)");
    }
    if (effect.copies < 1 || effect.copies > kMaxEchoCopies) {
      return fail("K must be 1.." + std::to_string(kMaxEchoCopies) + " copies");
    }
    if (effect.spacing < 1 || effect.spacing > 100000) return fail("D must be 1..100000 frames");
  } else if (all.starts_with("surface:")) {
    effect.kind = ObjectEffect::Kind::Surface;
    effect.surface = std::string(after("surface:"));
    if (effect.surface.empty()) return fail("expected surface:FILE (a surface file)");
  } else {
    return fail("not one of standstill@T, reverse, speed:K, remove, echo:K,D, surface:FILE");
  }
  return effect;
}

int object_layers(const ObjectEffect& effect, const ObjectSpan& span, int k, std::span<ObjectLayer> out) {
  int count = 0;
  const auto add = [&](int source, float opacity) {
    if (in_span(span, source) && count < static_cast<int>(out.size())) out[count++] = {source, opacity};
  };
  switch (effect.kind) {
    case ObjectEffect::Kind::Standstill:
      add(k < effect.frame ? k : effect.frame, 1.0F);
      break;
    case ObjectEffect::Kind::Reverse:
      if (in_span(span, k)) add(span.first + span.last - k, 1.0F);
      break;
    case ObjectEffect::Kind::Speed:
      if (span.first >= 0 && k >= span.first) {
        const double source = std::floor(span.first + (k - span.first) * effect.speed + 0.5);
        if (source <= span.last) add(static_cast<int>(source), 1.0F);
      }
      break;
    case ObjectEffect::Kind::Echo:
      for (int j = effect.copies; j >= 0; --j) {  // oldest first: the object itself on top
        const long long source = static_cast<long long>(k) - static_cast<long long>(j) * effect.spacing;
        if (source < 0) continue;
        add(static_cast<int>(source),
            static_cast<float>(effect.copies + 1 - j) / static_cast<float>(effect.copies + 1));
      }
      break;
    case ObjectEffect::Kind::Remove:
    case ObjectEffect::Kind::Surface:
      break;
  }
  return count;
}

bool frame_unchanged(const ObjectEffect& effect, const ObjectSpan& span, int k) {
  if (effect.kind == ObjectEffect::Kind::Surface) return false;  // it samples the volume: never a copy
  ObjectLayer layers[kMaxObjectLayers];
  const int count = object_layers(effect, span, k, layers);
  if (count == 0) return !in_span(span, k);
  return count == 1 && layers[0].source == k && layers[0].opacity == 1.0F;
}

Result<void> check_object_effect(const ObjectEffect& effect, const ObjectSpan& span) {
  if (span.first < 0) return bad_input(effect.text + ": the object mask is empty: there is no object to apply it to");
  if (effect.kind == ObjectEffect::Kind::Standstill) {
    const std::string frames = std::to_string(span.first) + ".." + std::to_string(span.last);
    if (effect.frame >= span.depth) {
      return bad_input(effect.text + ": the clip has " + std::to_string(span.depth) + " frames (0.." +
                       std::to_string(span.depth - 1) + ")");
    }
    if (!in_span(span, effect.frame)) {
      return bad_input(effect.text + ": the object is not in frame " + std::to_string(effect.frame) +
                       ": it is in frames " + frames);
    }
  }
  return {};
}

}  // namespace stfx
