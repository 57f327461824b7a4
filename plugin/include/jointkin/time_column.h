// The times of a trial's frames: owned, or read in place from a mapped file.
#pragma once

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <vector>

namespace jointkin {

/// One time per frame, seconds. A reader builds the column it owns (as a
/// std::vector<double>). A trial read in place (MappedMatTrial) keeps the
/// times where the file has them: copying a million frames' times into new
/// memory cost 10-20 ms of a 140 ms run, because memory a process touches for
/// the first time is what costs most on the machines this runs on
/// (docs/data-path.md). Such a column holds a share of whatever keeps its
/// values alive (the file's mapping), so copies of it stay valid.
///
/// Reading is the same either way, and never copies: elements are read-only.
/// The first change to a column read in place (push_back, assign, clear)
/// makes it a column of its own, so the file's values are never written
/// through. Build a column as a vector and assign it.
class TimeColumn {
  public:
    TimeColumn() = default;
    TimeColumn(std::vector<double> values) : owned_(std::move(values)) {}  // NOLINT: implicit
    TimeColumn(std::initializer_list<double> values) : owned_(values) {}

    /// `count` times at `values`, which stay valid as long as `keep` (not
    /// null) lives.
    static TimeColumn makeInPlace(const double* values, std::size_t count,
                                  std::shared_ptr<const void> keep);

    bool isInPlace() const { return keep_ != nullptr; }
    std::size_t size() const { return keep_ ? inPlaceCount_ : owned_.size(); }
    bool empty() const { return size() == 0; }
    const double* data() const { return keep_ ? inPlace_ : owned_.data(); }
    const double* begin() const { return data(); }
    const double* end() const { return data() + size(); }
    double operator[](std::size_t f) const { return data()[f]; }
    double front() const { return data()[0]; }
    double back() const { return data()[size() - 1]; }
    /// A copy as a vector, for code that keeps or changes one.
    std::vector<double> toVector() const { return {begin(), end()}; }

    /// Changes: a column read in place becomes a copy of its own first.
    void push_back(double t) { own().push_back(t); }
    void clear() { *this = TimeColumn(); }
    /// [first, last) may be this column's own values: they are copied
    /// before the column lets go of where they are kept.
    template <class It>
    void assign(It first, It last) {
        *this = TimeColumn(std::vector<double>(first, last));
    }

    /// Equal when the times are equal, wherever they are kept.
    friend bool operator==(const TimeColumn& a, const TimeColumn& b) {
        return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
    }
    friend bool operator==(const TimeColumn& a, const std::vector<double>& b) {
        return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
    }
    friend bool operator==(const std::vector<double>& a, const TimeColumn& b) { return b == a; }

  private:
    std::vector<double>& own();

    std::vector<double> owned_;
    std::shared_ptr<const void> keep_;  ///< set when the values are in place
    const double* inPlace_ = nullptr;
    std::size_t inPlaceCount_ = 0;
};

}  // namespace jointkin
