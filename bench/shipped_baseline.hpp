// The shipped Baseline (weights_tool/models/baseline.fhm), loaded once; a benchmark cannot run
// without it, so a failed load ends the program with the reason.
#pragma once

#include <frethand/nn/model.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

inline const frethand::Model& shipped_baseline() {
  static const frethand::Model model = [] {
    auto m = frethand::Model::load(std::string(FRETHAND_SHIPPED_MODELS) + "/baseline.fhm");
    if (!m) {
      std::fprintf(stderr, "cannot load the shipped model: %s\n", m.error().message.c_str());
      std::exit(1);
    }
    return std::move(m).value();
  }();
  return model;
}
