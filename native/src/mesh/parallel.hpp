// One way to spread independent per-item work (knot patches, knot UV maps) over threads: items
// taken in small chunks from a shared counter, so the result depends neither on the thread
// count nor on which thread did what, as long as each item writes only its own slot.
#pragma once

#include "ramus/error.hpp"
#include "ramus/limits.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <system_error>
#include <thread>
#include <type_traits>
#include <vector>

namespace ramus::mesh_detail {

// How for_each_item splits `count` items for `threads` (0: one per hardware thread): chunks of at
// most `max_chunk`, fewer on small inputs so that every thread gets several, and no more workers
// than chunks.
struct ItemSplit {
    std::size_t chunk = 1;
    unsigned workers = 1;
};
inline ItemSplit split_items(std::size_t count, int threads, std::size_t max_chunk) {
    const unsigned asked = threads > 0 ? static_cast<unsigned>(threads)
                                       : std::max(1u, std::thread::hardware_concurrency());
    ItemSplit split;
    split.chunk = std::clamp<std::size_t>(count / (8 * asked), 1, max_chunk);
    split.workers = static_cast<unsigned>(
        std::clamp<std::size_t>((count + split.chunk - 1) / split.chunk, 1, asked));
    return split;
}

// Calls work(i), or work(i, worker) with worker in [0, split_items(...).workers) naming the
// thread (for per-thread scratch; the calling thread is worker 0), for every i in [0, count),
// split as split_items says. Cancellation is checked between chunks. The first exception a call
// throws stops the others taking new chunks and is rethrown here once every thread has
// finished; if no thread can be started, the calling thread does it all.
template <typename Work>
void for_each_item(std::size_t count, int threads, const Control& control, std::size_t max_chunk,
                   Work&& work) {
    if (count == 0) return;
    const ItemSplit split = split_items(count, threads, max_chunk);
    const std::size_t chunk = split.chunk;
    const unsigned wanted = split.workers;
    std::atomic<std::size_t> next_chunk{0};
    std::atomic<bool> stop{false};
    auto run = [&](std::exception_ptr& failure, unsigned worker) {
        try {
            for (;;) {
                const std::size_t first = next_chunk.fetch_add(chunk, std::memory_order_relaxed);
                if (first >= count || stop.load(std::memory_order_relaxed)) return;
                if (control.cancelled()) throw CancelledError();
                for (std::size_t i = first; i < std::min(first + chunk, count); ++i) {
                    if constexpr (std::is_invocable_v<Work&, std::size_t, unsigned>)
                        work(i, worker);
                    else
                        work(i);
                }
            }
        } catch (...) {
            failure = std::current_exception();
            stop.store(true, std::memory_order_relaxed);
        }
    };
    std::vector<std::exception_ptr> failures(wanted);
    {
        std::vector<std::thread> helpers;
        helpers.reserve(wanted - 1);
        try {
            for (unsigned t = 1; t < wanted; ++t)
                helpers.emplace_back(run, std::ref(failures[t]), t);
        } catch (const std::system_error&) {
            // No more threads to be had: the ones started and this one do the work.
        }
        run(failures[0], 0u);
        for (std::thread& helper : helpers)
            helper.join();
    }
    for (const std::exception_ptr& failure : failures)
        if (failure) std::rethrow_exception(failure);
}

} // namespace ramus::mesh_detail
