// FreshRun: runs a visitor under a job record of its own, so that a benchmark over an archive
// that already holds the visitor's layer (from an earlier run) computes it again rather than
// finding it complete. Header-only, benchmarks only. Thread-safety: as the wrapped visitor.
#pragma once

#include <string>
#include <vector>

#include "engine/visit/visitor.hpp"

namespace asbuilt::bench {

class FreshRun final : public Visitor {
 public:
  FreshRun(const Visitor& inner, int run) : inner_(inner), run_(run) {}
  std::string name() const override { return inner_.name(); }
  std::string parameters() const override {
    return inner_.parameters() + " bench_run=" + std::to_string(run_);
  }
  std::vector<std::string> inputs() const override { return inner_.inputs(); }
  std::string output() const override { return inner_.output(); }
  LayerKind output_kind() const override { return inner_.output_kind(); }
  int halo() const override { return inner_.halo(); }
  Status CheckScan(const ScanInfo& scan) const override { return inner_.CheckScan(scan); }
  Status Visit(TileContext& context) const override { return inner_.Visit(context); }

 private:
  const Visitor& inner_;
  int run_;
};

}  // namespace asbuilt::bench
