#pragma once
// Why a controller refused to be configured or armed, in one sentence for the emulated rigs'
// RigRun::error (rig and bus mode say it the same way; rths-sim names the limit file when the
// arm was refused: the sentence then starts with "refused to arm").

#include <string>

#include "rths/control/controller.hpp"

namespace rths::sim {

template <class Ctl>
std::string describe_configure_failure(const Ctl& ctl, control::ConfigureStatus status) {
  std::string why = "bad controller settings";
  if (status == control::ConfigureStatus::bad_model) {
    if (ctl.build_result() == control::BuildResult::not_runnable) {
      char buf[320];
      why = model::describe(ctl.partition_check(), buf, sizeof buf);
    } else {
      why = control::describe(ctl.build_result());
    }
  } else if (status == control::ConfigureStatus::bad_substructure) {
    why = control::describe(ctl.configure_result());
  } else if (status == control::ConfigureStatus::bad_config && ctl.configure_error() != nullptr) {
    why = ctl.configure_error();
  }
  return "controller configuration failed: " + why;
}

template <class Ctl>
std::string describe_arm_failure(const Ctl& ctl, control::ArmStatus status) {
  std::string s = std::string("refused to arm: ") + control::describe(status);
  if (status == control::ArmStatus::artifact_rejected) s += std::string(": ") + limit::describe(ctl.last_arm_check());
  return s;
}

}  // namespace rths::sim
