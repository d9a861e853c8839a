#include "engine/run/first_error.hpp"

namespace asbuilt {

void FirstError::Set(Status status) {
  if (status.ok()) return;
  std::lock_guard lock(mutex_);
  if (first_.ok()) first_ = std::move(status);
  failed_.store(true, std::memory_order_relaxed);
}

Status FirstError::status() const {
  std::lock_guard lock(mutex_);
  return first_;
}

}  // namespace asbuilt
