// Line reassembly and the per-client output queue, below the sockets.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "line_reassembler.hpp"
#include "output_queue.hpp"
#include "watch_subscription.hpp"

namespace {

using imucal::api::LineReassembler;
using imucal::api::OutputQueue;
using Result = LineReassembler::Result;

std::vector<std::string> drain(LineReassembler& r) {
  std::vector<std::string> lines;
  std::string line;
  while (r.next(line) == Result::line) lines.push_back(line);
  return lines;
}

imucal::api::SharedBytes bytes(const std::string& s) {
  return std::make_shared<const std::string>(s);
}

}  // namespace

TEST(line_reassembler, every_split_of_a_stream_gives_the_same_lines) {
  const std::string stream = "{\"a\":1}\r\n\n{\"b\":2}\n{\"c\":3}\r\n";
  const std::vector<std::string> expected{"{\"a\":1}", "", "{\"b\":2}", "{\"c\":3}"};
  for (std::size_t i = 0; i <= stream.size(); ++i) {
    for (std::size_t j = i; j <= stream.size(); ++j) {
      LineReassembler r(64);
      std::vector<std::string> lines;
      for (const auto& piece : {stream.substr(0, i), stream.substr(i, j - i), stream.substr(j)}) {
        r.append(piece);
        for (auto& l : drain(r)) lines.push_back(l);
      }
      EXPECT_EQ(lines, expected) << "split at " << i << ", " << j;
    }
  }
}

TEST(line_reassembler, a_line_over_the_cap_is_oversize_with_or_without_its_lf) {
  std::string line;
  LineReassembler exact(8);
  exact.append("12345678\r\n");
  EXPECT_EQ(exact.next(line), Result::line);
  EXPECT_EQ(line, "12345678");

  LineReassembler complete(8);
  complete.append("123456789\n");
  EXPECT_EQ(complete.next(line), Result::oversize);

  LineReassembler partial(8);
  partial.append("12345678\r");  // could still be a line at the cap
  EXPECT_EQ(partial.next(line), Result::need_more);
  partial.append("9");
  EXPECT_EQ(partial.next(line), Result::oversize);
}

TEST(line_reassembler, the_remainder_at_end_of_stream_is_the_last_line) {
  LineReassembler r(16);
  r.append("one\ntwo");
  EXPECT_EQ(drain(r), std::vector<std::string>{"one"});
  std::string line;
  EXPECT_EQ(r.take_remainder(line), Result::line);
  EXPECT_EQ(line, "two");
  EXPECT_EQ(r.take_remainder(line), Result::need_more);
}

TEST(output_queue, full_queue_drops_the_oldest_notification_and_keeps_replies) {
  OutputQueue q(3);
  EXPECT_EQ(q.push(bytes("r1\n"), OutputQueue::Kind::reply), 0u);
  EXPECT_EQ(q.push(bytes("n1\n"), OutputQueue::Kind::notification), 0u);
  EXPECT_EQ(q.push(bytes("n2\n"), OutputQueue::Kind::notification), 0u);
  // WHEN full: a new notification replaces the oldest one
  EXPECT_EQ(q.push(bytes("n3\n"), OutputQueue::Kind::notification), 1u);
  // AND a reply always gets in, at the cost of a notification when there is one
  EXPECT_EQ(q.push(bytes("r2\n"), OutputQueue::Kind::reply), 1u);
  std::string out;
  for (const auto& b : q.prepare_write(10))
    out.append(static_cast<const char*>(b.data()), b.size());
  EXPECT_EQ(out, "r1\nn3\nr2\n");
  q.consume(out.size());
  EXPECT_TRUE(q.empty());
}

TEST(output_queue, the_byte_budget_bounds_notifications_and_stops_reading_for_replies) {
  // GIVEN a queue of 100 messages but 1000 bytes, holding notifications of 300 bytes
  OutputQueue q(100, 1000);
  const auto n300 = bytes(std::string(299, 'n') + "\n");
  for (int i = 0; i < 3; ++i) EXPECT_EQ(q.push(n300, OutputQueue::Kind::notification), 0u);
  // WHEN a fourth would pass the budget, THEN the oldest goes
  EXPECT_EQ(q.push(n300, OutputQueue::Kind::notification), 1u);
  EXPECT_EQ(q.bytes(), 900u);
  EXPECT_FALSE(q.replies_full());
  // WHEN a reply of 2000 bytes comes, THEN it gets in, every notification making room for it,
  // and the queue counts as full: the connection reads no further request until it drains
  EXPECT_EQ(q.push(bytes(std::string(1999, 'r') + "\n"), OutputQueue::Kind::reply), 3u);
  EXPECT_EQ(q.bytes(), 2000u);
  EXPECT_TRUE(q.replies_full());
  // AND once written, the budget is free again
  std::size_t written = 0;
  for (const auto& b : q.prepare_write(10)) written += b.size();
  q.consume(written);
  EXPECT_EQ(q.bytes(), 0u);
  EXPECT_FALSE(q.replies_full());
}

TEST(output_queue, replies_are_never_dropped_and_mark_the_queue_full) {
  OutputQueue q(2);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(q.push(bytes("r\n"), OutputQueue::Kind::reply), 0u);
  EXPECT_EQ(q.size(), 5u);
  EXPECT_TRUE(q.replies_full());
  // a notification has nowhere to go
  EXPECT_EQ(q.push(bytes("n\n"), OutputQueue::Kind::notification), 1u);
  EXPECT_EQ(q.size(), 5u);
}

TEST(output_queue, messages_being_written_are_never_dropped_and_partial_writes_resume) {
  OutputQueue q(2);
  q.push(bytes("aaaa\n"), OutputQueue::Kind::notification);
  q.push(bytes("bbbb\n"), OutputQueue::Kind::notification);
  ASSERT_EQ(q.prepare_write(1).size(), 1u);  // "aaaa\n" in flight
  // WHEN full during the write, the one not in flight goes
  EXPECT_EQ(q.push(bytes("cccc\n"), OutputQueue::Kind::notification), 1u);
  q.consume(2);  // "aa" written
  // the partly written message must stay too
  EXPECT_EQ(q.push(bytes("dddd\n"), OutputQueue::Kind::notification), 1u);
  std::string out;
  for (const auto& b : q.prepare_write(10))
    out.append(static_cast<const char*>(b.data()), b.size());
  EXPECT_EQ(out, "aa\ndddd\n");
}

TEST(watch_subscription, pacing_sends_at_most_one_per_period_and_holds_the_latest) {
  using Clock = imucal::api::WatchSubscription::Clock;
  imucal::api::WatchSubscription s;
  imucal::api::WatchRequest request;
  request.rate_hz = 10.0;  // 100 ms
  s.start(request);
  const Clock::time_point t0{};
  const auto ms = [&](int n) { return t0 + std::chrono::milliseconds(n); };
  // GIVEN offers every 5 ms for 1 s on a synthetic clock
  int sent = 0;
  std::vector<imucal::api::SharedBytes> due;
  for (int k = 0; k <= 200; ++k) {
    s.take_due(ms(5 * k), due);
    if (s.offer("calibration", "imu0", bytes(std::to_string(k)), ms(5 * k))) ++sent;
  }
  sent += static_cast<int>(due.size());
  // THEN 10 Hz over [0, 1 s]: at most floor(1.0·10) + 1
  EXPECT_LE(sent, 11);
  EXPECT_GE(sent, 10);
  // AND the last offer is held, due one period after the last send
  ASSERT_TRUE(s.next_due().has_value());
  due.clear();
  s.take_due(*s.next_due(), due);
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(*due[0], "200");
}
