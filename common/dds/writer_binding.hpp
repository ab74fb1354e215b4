#pragma once
// Accept a topic's samples from one writer only (defence in depth beside DDS-Security): the first
// writer heard is bound; samples of any other writer are foreign and rejected, counted, and the
// first sample of each new foreign writer is reported once (so the caller logs it once). The
// binding moves to another writer only when the bound one is gone (unmatched or not alive, as the
// Reader sees it: Reader::writer_presence), and then to the first writer heard after that.
//
// Used by the gateway for joint_command (only the controller's writer moves the actuators) and by
// the controller for policy_snapshot (one learner at a time). Pure logic, fixed size, no
// allocation: it runs on the 1 kHz threads.
#include <array>
#include <cstddef>
#include <cstdint>

#include "dds/sequence_tracker.hpp"  // WriterId

namespace exo::dds {

enum class WriterPresence : std::uint8_t {
  kPresent,  // matched and alive
  kGone,     // unmatched, or its liveliness lease expired
  kUnknown,  // cannot tell without waiting (or the table is full): treated as present
};

class WriterBinding {
 public:
  enum class Verdict : std::uint8_t {
    kAccepted,      // from the bound writer
    kBound,         // the first writer heard: now bound, accepted
    kRebound,       // the bound writer was gone: bound to this one, accepted
    kForeign,       // another writer while the bound one is present: rejected
    kForeignFirst,  // ... and the first sample of this foreign writer (log it)
  };
  static constexpr std::size_t kMaxRememberedForeign = 16;

  // `bound_presence` is asked only when `writer` is not the bound one.
  template <class PresenceOf>
  Verdict check(const WriterId& writer, PresenceOf&& bound_presence) noexcept {
    if (!bound_) {
      bind(writer);
      return Verdict::kBound;
    }
    if (writer == bound_writer_) {
      ++accepted_;
      return Verdict::kAccepted;
    }
    if (bound_presence(bound_writer_) == WriterPresence::kGone) {
      bind(writer);
      ++rebinds_;
      return Verdict::kRebound;
    }
    ++rejected_;
    return remember_foreign(writer) ? Verdict::kForeignFirst : Verdict::kForeign;
  }

  static bool accepted(Verdict verdict) noexcept {
    return verdict == Verdict::kAccepted || verdict == Verdict::kBound ||
           verdict == Verdict::kRebound;
  }

  bool bound() const noexcept { return bound_; }
  const WriterId& bound_writer() const noexcept { return bound_writer_; }
  std::uint64_t accepted_samples() const noexcept { return accepted_; }
  std::uint64_t rejected_samples() const noexcept { return rejected_; }
  // Distinct foreign writers seen (exact up to kMaxRememberedForeign, a lower bound beyond).
  std::uint32_t foreign_writers() const noexcept { return foreign_writers_; }
  std::uint64_t rebinds() const noexcept { return rebinds_; }

 private:
  void bind(const WriterId& writer) noexcept {
    bound_ = true;
    bound_writer_ = writer;
    ++accepted_;
    // A writer that was foreign and is now bound no longer counts as seen-foreign for logging.
    for (std::size_t i = 0; i < remembered_; ++i) {
      if (foreign_[i] == writer) foreign_[i] = foreign_[--remembered_];
    }
  }
  bool remember_foreign(const WriterId& writer) noexcept {
    for (std::size_t i = 0; i < remembered_; ++i) {
      if (foreign_[i] == writer) return false;
    }
    ++foreign_writers_;
    if (remembered_ < kMaxRememberedForeign) foreign_[remembered_++] = writer;
    return true;
  }

  bool bound_ = false;
  WriterId bound_writer_{};
  std::array<WriterId, kMaxRememberedForeign> foreign_{};
  std::size_t remembered_ = 0;
  std::uint64_t accepted_ = 0, rejected_ = 0, rebinds_ = 0;
  std::uint32_t foreign_writers_ = 0;
};

}  // namespace exo::dds
