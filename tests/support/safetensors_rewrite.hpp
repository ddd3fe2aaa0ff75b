// Test support: a safetensors file rewritten tensor by tensor (renamed, dropped, reshaped), for
// the weight-import tests that feed the importer variants of a fixture.
#pragma once

#include <lookaround/adapters/safetensors.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace lookaround::testing {

/// Rewrites a parsed file: `edit(name, values, shape)` may rename (return the new name), drop
/// (return "") or change the values and shape of each tensor; metadata replaced by `meta`.
template <class F>
std::vector<std::byte> rewrite_safetensors(const adapters::SafetensorsView& v, F edit,
                                           const std::map<std::string, std::string>& meta) {
  std::vector<std::vector<float>> values;
  std::vector<adapters::SafetensorsOut> out;
  values.reserve(v.tensors.size());
  for (const auto& t : v.tensors) {
    std::vector<float> x(t.elements);
    adapters::safetensors_to_float(t, x.data());
    std::vector<std::uint64_t> shape = t.shape;
    const std::string name = edit(t.name, x, shape);
    if (name.empty()) continue;
    values.push_back(std::move(x));
    out.push_back({name, shape, values.back().data(), t.dtype == "I64" ? "I64" : "F32"});
  }
  return adapters::safetensors_bytes(out, meta);
}

}  // namespace lookaround::testing
