// The FIFO between the offline runner's tracking and estimation threads: order, capacity, close.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "offline/bounded_queue.h"

namespace vins_estimator {
namespace offline {
namespace {

TEST(BoundedQueue, ConsumerSeesEveryItemInOrderAcrossThreads) {
  BoundedQueue<int> queue(4);  // small: the producer blocks often
  std::vector<int> received;
  std::thread consumer([&] {
    while (std::optional<int> item = queue.pop()) received.push_back(*item);
  });
  for (int i = 0; i < 10000; ++i) ASSERT_TRUE(queue.push(i));
  queue.close();
  consumer.join();
  ASSERT_EQ(received.size(), 10000u);
  for (int i = 0; i < 10000; ++i) ASSERT_EQ(received[i], i);
}

TEST(BoundedQueue, CloseDrainsQueuedItemsThenEnds) {
  BoundedQueue<int> queue(8);
  ASSERT_TRUE(queue.push(1));
  ASSERT_TRUE(queue.push(2));
  queue.close();
  EXPECT_FALSE(queue.push(3)) << "a closed queue takes nothing";
  EXPECT_EQ(queue.pop(), std::optional<int>(1));
  EXPECT_EQ(queue.pop(), std::optional<int>(2));
  EXPECT_EQ(queue.pop(), std::nullopt);
}

TEST(BoundedQueue, CloseReleasesABlockedProducer) {
  BoundedQueue<int> queue(1);
  ASSERT_TRUE(queue.push(0));
  std::atomic<bool> returned{false};
  bool accepted = true;
  std::thread producer([&] {
    accepted = queue.push(1);  // blocks: the queue is full
    returned = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(returned.load());
  queue.close();  // what the estimator thread does when it fails
  producer.join();
  EXPECT_TRUE(returned.load());
  EXPECT_FALSE(accepted);
}

}  // namespace
}  // namespace offline
}  // namespace vins_estimator
