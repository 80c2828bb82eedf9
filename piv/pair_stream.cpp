#include "piv/pair_stream.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace gd::piv {

PairStream::PairStream(FrameSource& source, PairSelection s) : src_(source), sel_(s) {
  if (s.first < 0) throw Error("--first", "must be >= 0");
  if (s.stride < 1) throw Error("--stride", "must be >= 1");
  if (s.gap < 1) throw Error("--gap", "must be >= 1");
  if (s.max_pairs == 0 || s.max_pairs < -1) throw Error("--pairs", "must be positive");
}

long PairStream::expected_pairs() const {
  const long n = src_.size();
  if (n < 0) return -1;
  const long taken = n > sel_.first ? (n - sel_.first + sel_.stride - 1) / sel_.stride : 0;
  long pairs = std::max(0L, taken - sel_.gap);
  if (sel_.max_pairs > 0) pairs = std::min(pairs, sel_.max_pairs);
  return pairs;
}

std::optional<FramePair> PairStream::next() {
  if (sel_.max_pairs > 0 && produced_ >= sel_.max_pairs) return std::nullopt;
  while (static_cast<long>(held_.size()) < sel_.gap + 1) {
    std::optional<Frame> f = src_.next();
    if (!f) return std::nullopt;
    if (f->index < sel_.first || (f->index - sel_.first) % sel_.stride != 0) continue;
    held_.push_back(std::move(*f));
  }
  FramePair p{held_.front(), held_.back()};
  held_.pop_front();
  ++produced_;
  return p;
}

}  // namespace gd::piv
