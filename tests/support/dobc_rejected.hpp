#pragma once
// After dobc::Loop over a dobc::Dobc rejected a sample for a non-finite command (the composite
// proposes its observer and baseline and commits them with the command only when it is
// finite): the loop, the composite, its observer and its baseline as they were before the
// sample (`before`, a copy of the loop taken then). Used by test_adrc (LinearEso + a law) and
// test_loop (LinearDo + StateFeedback).
#include "dobc/core/status.hpp"
#include "support/check.hpp"

namespace dobc_test {

template <class L>
void check_dobc_sample_rejected(const L& a, const L& before) {
  CHECK(a.status() == dobc::StepStatus::rejected_nonfinite);
  CHECK(a.controller().status() == dobc::StepStatus::rejected_nonfinite);
  CHECK(a.controller().observer().state() == before.controller().observer().state());
  CHECK(a.controller().observer().time() == before.controller().observer().time());
  CHECK(a.controller().disturbance_estimate() == before.controller().disturbance_estimate());
  CHECK(a.controller().compensation() == before.controller().compensation());
  CHECK(a.command() == before.command());
  // the baseline: its held command and its status as they were (proposed, not updated)
  CHECK(a.controller().baseline().status() == dobc::StepStatus::ok);
  CHECK(a.controller().baseline().snapshot().u == before.controller().baseline().snapshot().u);
}

}  // namespace dobc_test
