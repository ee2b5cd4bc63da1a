// Keeping the items of a range that pass a test, in their order, in parallel: the fitting's
// whole-mesh steps collect their movers this way (the serial collection loops were a large
// serial share of them with two threads). The result is that of the serial loop.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include <tbb/parallel_for.h>

namespace pm
{
// v.resize(size), with the capacity push_back one at a time would have left (doubling from
// the capacity now): an exact fit would be outgrown at the next call, and its reallocation
// (old and new buffer at once) was a new memory peak of the smoother's whole-band moves.
template <class V> void resizeAsPushBack(V& v, std::size_t size)
{
    if (size > v.capacity())
    {
        std::size_t cap = std::max<std::size_t>(v.capacity(), 1);
        while (cap < size) cap *= 2;
        v.reserve(cap);
    }
    v.resize(size);
}

// Counts the i in [0, n) with keep(i), calls grow(count), then emit(i, k) for the k-th of
// them (k from 0, ascending with i). keep is called twice per item (for the count, then for
// the writes), so it should be cheap; emit calls run in parallel, each with its own k.
template <class Keep, class Grow, class Emit>
std::size_t compactInOrder(std::size_t n, const Keep& keep, const Grow& grow, const Emit& emit)
{
    // Few items: in this thread (the parallel passes pay only for many).
    if (n < 16384)
    {
        std::size_t nKept = 0;
        for (std::size_t i = 0; i < n; ++i) nKept += keep(i) ? 1 : 0;
        grow(nKept);
        for (std::size_t i = 0, k = 0; i < n; ++i)
        {
            if (keep(i)) emit(i, k++);
        }
        return nKept;
    }
    constexpr std::size_t block = 4096;
    const std::size_t nBlocks = (n + block - 1) / block;
    std::vector<std::size_t> blockFirst(nBlocks + 1, 0);
    tbb::parallel_for(std::size_t(0), nBlocks,
                      [&](std::size_t b)
                      {
                          std::size_t count = 0;
                          const std::size_t end = std::min(n, block * b + block);
                          for (std::size_t i = block * b; i < end; ++i) count += keep(i) ? 1 : 0;
                          blockFirst[b + 1] = count;
                      });
    for (std::size_t b = 0; b < nBlocks; ++b) blockFirst[b + 1] += blockFirst[b];
    const std::size_t nKept = blockFirst[nBlocks];
    grow(nKept);
    tbb::parallel_for(std::size_t(0), nBlocks,
                      [&](std::size_t b)
                      {
                          std::size_t k = blockFirst[b];
                          const std::size_t end = std::min(n, block * b + block);
                          for (std::size_t i = block * b; i < end; ++i)
                          {
                              if (keep(i)) emit(i, k++);
                          }
                      });
    return nKept;
}
} // namespace pm
