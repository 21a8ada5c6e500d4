#include "server/admission.h"

namespace lightcast::server {

Admission::Ticket& Admission::Ticket::operator=(Ticket&& other) noexcept {
  if (this != &other) {
    release();
    owner_ = other.owner_;
    other.owner_ = nullptr;
  }
  return *this;
}

void Admission::Ticket::release() {
  if (owner_) owner_->leave();
  owner_ = nullptr;
}

Admission::Outcome Admission::enter(std::chrono::steady_clock::time_point deadline,
                                    Ticket& ticket) {
  std::unique_lock lock(mutex_);
  if (draining_) return Outcome::draining;
  if (running_ < workers_ && waiting_ == 0) {
    ++running_;
    ticket = Ticket(this);
    return Outcome::admitted;
  }
  if (waiting_ >= queue_) return Outcome::overloaded;
  ++waiting_;
  // First come, first served is not guaranteed by a condition variable, but every waiter gets a
  // slot or its deadline; the queue bound is what protects the server.
  const bool got = changed_.wait_until(lock, deadline, [&] { return running_ < workers_; });
  --waiting_;
  if (!got) {
    changed_.notify_all();
    return Outcome::timed_out;
  }
  ++running_;
  ticket = Ticket(this);
  return Outcome::admitted;
}

void Admission::leave() {
  {
    std::lock_guard lock(mutex_);
    --running_;
  }
  changed_.notify_all();
}

void Admission::start_draining() {
  {
    std::lock_guard lock(mutex_);
    draining_ = true;
  }
  changed_.notify_all();
}

bool Admission::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return running_ == 0 && waiting_ == 0; });
}

bool Admission::ready() const {
  std::lock_guard lock(mutex_);
  if (draining_) return false;
  const bool slot_free = running_ < workers_ && waiting_ == 0;
  return slot_free || waiting_ < queue_;
}

size_t Admission::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

size_t Admission::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

}  // namespace lightcast::server
