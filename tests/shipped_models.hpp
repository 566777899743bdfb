// The shipped models (weights_tool/models/) for the tests that run the synthesizer with them.
#pragma once

#include <frethand/nn/model.hpp>

#include <doctest/doctest.h>

#include <string>
#include <utility>

namespace test {

// "baseline.fhm" or "notes_only.fhm"; the test stops if it does not load.
inline frethand::Model shipped_model(const std::string& name) {
  const std::string path = std::string(FRETHAND_SOURCE_DIR) + "/weights_tool/models/" + name;
  frethand::nn::Result<frethand::Model> m = frethand::Model::load(path);
  REQUIRE_MESSAGE(m.ok(), path << ": " << m.error().message);
  return std::move(m).value();
}

} // namespace test
