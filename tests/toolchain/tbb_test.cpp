// TBB: the parallel loops of the simulator and the stages.
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <functional>

#include <gtest/gtest.h>

TEST(Toolchain, TbbParallelReduce) {
  const long n = 1000000;
  const long sum = tbb::parallel_reduce(
      tbb::blocked_range<long>(0, n), 0L,
      [](const tbb::blocked_range<long>& r, long acc) {
        for (long i = r.begin(); i != r.end(); ++i) acc += i;
        return acc;
      },
      std::plus<long>());
  EXPECT_EQ(sum, n * (n - 1) / 2);
}
