// Work on several threads, results in submission order. The producer submits inputs (e.g. blocks
// of lines, batches of Label Studio tasks); workers turn each into a result; results are consumed
// strictly in submission order on the producer's thread, so outputs, error order and "first seen"
// rules are those of a sequential run. At most 2 inputs per thread are in flight, so memory stays
// bounded. With threads <= 1 everything runs inline in submit(). An exception thrown by work (e.g.
// std::bad_alloc) stops the pool and is rethrown on the producer's thread, from submit() or
// finish(), so the command's one handler reports it.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

namespace imdial {

// Worker threads to use by default: the hardware's, at most 8.
unsigned default_parse_threads();

template <class In, class Out>
class OrderedPool {
 public:
  // work(In&, worker) -> Out, worker in [0, threads) (per-thread state); consume(Out&&) -> bool,
  // false to stop: later results are dropped and stopped() turns true.
  OrderedPool(unsigned threads, std::function<Out(In&, unsigned)> work, std::function<bool(Out&&)> consume)
      : work_(std::move(work)), consume_(std::move(consume)), limit_(2 * std::max(threads, 1u)) {
    if (threads <= 1) return;
    for (unsigned t = 0; t < threads; ++t) pool_.emplace_back([this, t] { run(t); });
  }
  OrderedPool(const OrderedPool&) = delete;
  OrderedPool& operator=(const OrderedPool&) = delete;
  ~OrderedPool() {
    try {
      finish();
    } catch (...) {  // the producer is already unwinding, or never called finish()
    }
  }

  unsigned workers() const { return pool_.empty() ? 1u : static_cast<unsigned>(pool_.size()); }
  bool stopped() const { return stopped_; }

  void submit(In in) {
    if (stopped_) return;
    if (pool_.empty()) {
      Out out = work_(in, 0);
      if (!consume_(std::move(out))) stopped_ = true;
      spare_.push_back(std::move(in));
      return;
    }
    std::unique_lock lock(mu_);
    for (drain(lock); produced_ - consumed_ >= limit_ && !stopped_; drain(lock)) result_ready_.wait(lock);
    if (stopped_) {
      rethrow(lock);
      return;
    }
    todo_.emplace_back(produced_++, std::move(in));
    work_ready_.notify_one();
  }

  // An input to refill (a finished one, moved back), so big buffers are reused, not reallocated:
  // a fresh multi-MiB buffer per block costs more in page faults than parsing its contents.
  In recycle() {
    std::unique_lock lock(mu_);
    if (spare_.empty()) return In();
    In in = std::move(spare_.back());
    spare_.pop_back();
    return in;
  }

  // Waits for every submitted input and consumes the remaining results.
  void finish() {
    if (pool_.empty()) return;
    {
      std::unique_lock lock(mu_);
      reading_ = false;
      work_ready_.notify_all();
      for (drain(lock); consumed_ < produced_; drain(lock)) result_ready_.wait(lock);
    }
    for (std::thread& t : pool_) t.join();
    pool_.clear();
    std::unique_lock lock(mu_);
    rethrow(lock);
  }

 private:
  void run(unsigned worker) {
    std::unique_lock lock(mu_);
    for (;;) {
      work_ready_.wait(lock, [&] { return !todo_.empty() || !reading_; });
      if (todo_.empty()) return;
      auto [index, in] = std::move(todo_.front());
      todo_.erase(todo_.begin());
      lock.unlock();
      std::optional<Out> out;
      std::exception_ptr error;
      try {
        out.emplace(work_(in, worker));
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      if (out) done_.emplace(index, std::move(*out));
      else failed_.emplace(index, error);
      spare_.push_back(std::move(in));
      result_ready_.notify_all();
    }
  }
  // Consumes finished results in order; called with the lock held, releases it while consuming.
  void drain(std::unique_lock<std::mutex>& lock) {
    for (;;) {
      if (auto f = failed_.find(consumed_); f != failed_.end()) {
        if (!stopped_) error_ = f->second;  // the first failure in order; later results are dropped
        stopped_ = true;
        failed_.erase(f);
        ++consumed_;
        continue;
      }
      auto it = done_.find(consumed_);
      if (it == done_.end()) return;
      Out out = std::move(it->second);
      done_.erase(it);
      ++consumed_;
      if (stopped_) continue;  // after a stop, results are only collected
      lock.unlock();
      const bool go_on = consume_(std::move(out));
      lock.lock();
      if (!go_on) stopped_ = true;
    }
  }
  // Rethrows a worker's exception once; called with the lock held.
  void rethrow(std::unique_lock<std::mutex>& lock) {
    if (!error_) return;
    std::exception_ptr e = std::exchange(error_, nullptr);
    lock.unlock();
    std::rethrow_exception(e);
  }

  std::function<Out(In&, unsigned)> work_;
  std::function<bool(Out&&)> consume_;
  const std::size_t limit_;
  std::vector<std::thread> pool_;
  std::mutex mu_;
  std::condition_variable work_ready_, result_ready_;
  std::vector<std::pair<std::size_t, In>> todo_;  // small: at most limit_ entries
  std::map<std::size_t, Out> done_;
  std::map<std::size_t, std::exception_ptr> failed_;
  std::exception_ptr error_;
  std::vector<In> spare_;
  std::size_t produced_ = 0, consumed_ = 0;
  bool reading_ = true;
  bool stopped_ = false;
};

}  // namespace imdial
