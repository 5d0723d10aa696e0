// Parsing a JSON Lines file on several threads with results in file order. The calling thread
// reads blocks of whole lines (LineReader, so the line limit holds); worker threads turn each
// block into a result; the calling thread consumes the results strictly in block order, so
// output, error order and "first seen" rules are the same as a sequential read. At most a few
// blocks per thread are in flight, so memory stays bounded by the block size, not the file.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "imdial/formats/lines.h"

namespace imdial {

struct LineBlock {
  struct Line {
    std::size_t offset = 0, size = 0;
    std::int64_t number = 0;  // 1-based line number in the file
    bool overlong = false;    // longer than the limit: no text
  };
  std::string text;
  std::vector<Line> lines;
  std::string_view view(const Line& l) const { return std::string_view(text).substr(l.offset, l.size); }
};

// Fills `block` with the next lines, about `target_bytes` of text; false when there were none.
bool read_line_block(LineReader& reader, LineBlock& block, std::size_t target_bytes = 4u << 20);

// Worker threads to use by default: the hardware's, at most 8.
unsigned default_parse_threads();

// work(const LineBlock&) -> Out runs on `threads` worker threads (inline when threads <= 1);
// consume(Out&&) runs on the calling thread in block order. Returns false on a read error.
template <class Work, class Consume>
bool for_each_line_block(std::istream& in, std::size_t max_line, unsigned threads, Work work, Consume consume,
                         std::size_t block_bytes = 4u << 20) {
  using Out = decltype(work(std::declval<const LineBlock&>()));
  LineReader reader(in, max_line);
  if (threads <= 1) {
    LineBlock block;
    while (read_line_block(reader, block, block_bytes)) consume(work(block));
    return !reader.bad();
  }
  std::mutex mu;
  std::condition_variable work_ready, result_ready;
  std::vector<std::pair<std::size_t, LineBlock>> todo;  // small: at most `limit` entries
  std::map<std::size_t, Out> done;
  // Blocks are reused: a fresh multi-MiB buffer per block costs more in page faults than the
  // parsing of its lines.
  std::vector<LineBlock> spare;
  bool reading = true;
  std::size_t produced = 0, consumed = 0;
  const std::size_t limit = 2 * static_cast<std::size_t>(threads);

  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      std::unique_lock lock(mu);
      for (;;) {
        work_ready.wait(lock, [&] { return !todo.empty() || !reading; });
        if (todo.empty()) return;
        auto [index, block] = std::move(todo.front());
        todo.erase(todo.begin());
        lock.unlock();
        Out out = work(block);
        lock.lock();
        done.emplace(index, std::move(out));
        spare.push_back(std::move(block));
        result_ready.notify_all();
      }
    });
  // Consumes finished results in order; called with the lock held, releases it while consuming.
  auto drain = [&](std::unique_lock<std::mutex>& lock) {
    for (auto it = done.find(consumed); it != done.end(); it = done.find(consumed)) {
      Out out = std::move(it->second);
      done.erase(it);
      lock.unlock();
      consume(std::move(out));
      lock.lock();
      ++consumed;
    }
  };
  LineBlock block;
  while (read_line_block(reader, block, block_bytes)) {
    std::unique_lock lock(mu);
    for (drain(lock); produced - consumed >= limit; drain(lock)) result_ready.wait(lock);
    todo.emplace_back(produced++, std::move(block));
    block = LineBlock();
    if (!spare.empty()) {
      block = std::move(spare.back());
      spare.pop_back();
    }
    work_ready.notify_one();
  }
  {
    std::unique_lock lock(mu);
    reading = false;
    work_ready.notify_all();
    for (drain(lock); consumed < produced; drain(lock)) result_ready.wait(lock);
  }
  for (std::thread& t : pool) t.join();
  return !reader.bad();
}

}  // namespace imdial
