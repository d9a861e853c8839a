#include "tools/cli/interrupt.hpp"

namespace asbuilt::cli {
namespace {

// A signal handler may only touch a lock-free atomic.
std::atomic<bool> g_interrupted{false};

extern "C" void OnJobInterrupt(int) {
  g_interrupted.store(true);
}

}  // namespace

InterruptFlag::InterruptFlag(bool also_terminate) : also_terminate_(also_terminate) {
  g_interrupted.store(false);
  struct sigaction action {};
  action.sa_handler = OnJobInterrupt;
  sigaction(SIGINT, &action, &previous_);
  if (also_terminate_) sigaction(SIGTERM, &action, &previous_term_);
}

InterruptFlag::~InterruptFlag() {
  sigaction(SIGINT, &previous_, nullptr);
  if (also_terminate_) sigaction(SIGTERM, &previous_term_, nullptr);
}

const std::atomic<bool>* InterruptFlag::flag() const {
  return &g_interrupted;
}

}  // namespace asbuilt::cli
