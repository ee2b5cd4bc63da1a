// DisjointSets: union-find over 0..n-1 with path halving, whose root is always the lowest
// member of its set, so that numbering the sets in one ascending pass follows the element
// order (the connected parts of a surface, its regions between feature edges, the boundary
// faces between feature chains). Deterministic: the sets and their numbers depend only on
// which pairs were joined, not on the order.
#pragma once

#include <numeric>
#include <utility>
#include <vector>

#include "core/Types.hpp"

namespace pm
{
class DisjointSets
{
public:
    explicit DisjointSets(label n = 0) { reset(n); }
    // n singletons again, keeping the room (a set reused in a loop allocates once).
    void reset(label n)
    {
        parent_.resize(n);
        std::iota(parent_.begin(), parent_.end(), 0);
    }

    label find(label x)
    {
        while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
        return x;
    }
    void join(label a, label b)
    {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) std::swap(a, b);
        parent_[a] = b;
    }
    label count()
    {
        label n = 0;
        for (label i = 0; i < static_cast<label>(parent_.size()); ++i) n += find(i) == i;
        return n;
    }
    // The set number of every element (0, 1, ... by lowest member), in place of the forest:
    // every non-root links to a lower element, already numbered when the pass reaches it.
    std::vector<label> numbers(label& nSets) &&
    {
        nSets = 0;
        for (label t = 0; t < static_cast<label>(parent_.size()); ++t)
            parent_[t] = parent_[t] == t ? nSets++ : parent_[parent_[t]];
        return std::move(parent_);
    }

private:
    std::vector<label> parent_;
};
} // namespace pm
