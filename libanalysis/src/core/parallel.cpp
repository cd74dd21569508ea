#include "motionkit/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace motionkit {

unsigned resolve_threads(unsigned requested) {
  if (requested) return requested;
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(size_t n, unsigned threads, const std::function<void(size_t)>& body) {
  const size_t workers = std::min<size_t>(resolve_threads(threads), n);
  if (workers <= 1) {
    for (size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    for (size_t i; !stop && (i = next++) < n;) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void ordered_for(size_t n, unsigned threads, size_t window, const std::function<void(size_t)>& compute,
                 const std::function<void(size_t)>& consume) {
  window = std::max<size_t>(window, 1);
  const size_t total_threads = std::min<size_t>(resolve_threads(threads), n);
  if (total_threads <= 1) {
    for (size_t i = 0; i < n; ++i) {
      compute(i);
      consume(i);
    }
    return;
  }
  std::mutex mutex;
  std::condition_variable computed, freed;
  std::vector<char> ready(window, 0);  // slot i % window holds a computed, unconsumed i
  size_t next = 0, consumed = 0;
  bool stop = false;
  std::exception_ptr error;
  auto fail = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error) error = std::current_exception();
    stop = true;
    computed.notify_all();
    freed.notify_all();
  };
  // Under the lock: the next index to compute, or n when none may start now.
  auto claim = [&]() -> size_t { return (next < n && next < consumed + window) ? next++ : n; };
  auto work = [&] {
    while (true) {
      size_t i;
      {
        std::unique_lock<std::mutex> lock(mutex);
        freed.wait(lock, [&] { return stop || next >= n || next < consumed + window; });
        if (stop || next >= n) return;
        i = next++;
      }
      try {
        compute(i);
      } catch (...) {
        fail();
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ready[i % window] = 1;
      computed.notify_all();
    }
  };
  // threads − 1 workers; the caller is the last thread: it consumes in order and, while the
  // next result is not ready, computes too (so `threads` threads are busy, none oversubscribed).
  std::vector<std::thread> pool;
  for (size_t w = 1; w < total_threads; ++w) pool.emplace_back(work);
  std::unique_lock<std::mutex> lock(mutex);
  // f(i) outside the lock; false when it threw (recorded by fail()).
  auto unlocked = [&](const std::function<void(size_t)>& f, size_t i) {
    lock.unlock();
    bool done = true;
    try {
      f(i);
    } catch (...) {
      fail();
      done = false;
    }
    lock.lock();
    return done;
  };
  while (!stop && consumed < n) {
    if (ready[consumed % window]) {
      ready[consumed % window] = 0;
      const size_t i = consumed;
      if (!unlocked(consume, i)) break;
      consumed = i + 1;
      freed.notify_all();
    } else if (const size_t i = claim(); i < n) {
      if (!unlocked(compute, i)) break;
      ready[i % window] = 1;
    } else {
      computed.wait(lock, [&] { return stop || ready[consumed % window]; });
    }
  }
  lock.unlock();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace motionkit
