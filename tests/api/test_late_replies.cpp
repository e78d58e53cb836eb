// Replies that come later (RpcHandler::call_later): the fake handler's `slow` calls wait until
// the test completes them. Meanwhile other clients are served; the reply keeps its client's
// order and its batch's array; a client or server gone by then is not answered.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "raw_client.hpp"
#include "server_harness.hpp"

namespace {

using imucal::api::CallOutcome;
using imucal::api::RpcError;
using imucal::test_support::RawClient;
using imucal::test_support::ServerHarness;
using Json = nlohmann::json;

constexpr const char* kSlowLine = R"({"jsonrpc":"2.0","id":1,"method":"slow"})";

// Completes the `index`th slow call on the io thread.
void complete_slow_call(ServerHarness& server, std::size_t index, CallOutcome outcome) {
  server.on_io([&] { server.handler().late_replies.at(index)(std::move(outcome)); });
}

}  // namespace

TEST(late_replies, other_clients_are_served_while_a_reply_waits_and_its_client_keeps_its_order) {
  // GIVEN a client whose line of a slow call and a version call was read
  ServerHarness server;
  RawClient waiting(server.socket_path());
  ASSERT_TRUE(waiting.send(std::string(kSlowLine) + "\n" +
                           R"({"jsonrpc":"2.0","id":2,"method":"version"})" + "\n"));
  ASSERT_TRUE(server.handler().wait_for_slow_calls(1));

  // WHEN another client calls while the slow call is not answered
  RawClient other(server.socket_path());
  const Json version = other.call(R"({"jsonrpc":"2.0","id":7,"method":"version"})");

  // THEN it is answered, the waiting client is not yet, and once the call completes the
  // waiting client gets its replies in the order it asked
  EXPECT_EQ(version.at("id"), 7);
  EXPECT_FALSE(waiting.read_line(0).has_value());
  complete_slow_call(server, 0, Json{{"done", true}});
  const Json slow = waiting.read_json();
  EXPECT_EQ(slow.at("id"), 1);
  EXPECT_EQ(slow.at("result"), (Json{{"done", true}}));
  EXPECT_EQ(waiting.read_json().at("id"), 2);
}

TEST(late_replies, a_batch_with_late_replies_is_one_array_in_request_order) {
  // GIVEN a batch of a slow call, a version call, a slow notification and another version call
  ServerHarness server;
  RawClient client(server.socket_path());
  ASSERT_TRUE(client.send(
      R"([{"jsonrpc":"2.0","id":1,"method":"slow"},{"jsonrpc":"2.0","id":2,"method":"version"},)"
      R"({"jsonrpc":"2.0","method":"slow"},{"jsonrpc":"2.0","id":3,"method":"version"}])"
      "\n"));
  ASSERT_TRUE(server.handler().wait_for_slow_calls(2));

  // WHEN the notification completes, and then the call fails
  complete_slow_call(server, 1, Json{{"ignored", true}});
  EXPECT_FALSE(client.read_line(0).has_value());
  complete_slow_call(server, 0, RpcError(-32001, "disk full"));

  // THEN the reply is one array of the three replies due, in request order
  const Json replies = client.read_json();
  ASSERT_TRUE(replies.is_array());
  ASSERT_EQ(replies.size(), 3u);
  EXPECT_EQ(replies[0].at("id"), 1);
  EXPECT_EQ(replies[0].at("error").at("code"), -32001);
  EXPECT_EQ(replies[0].at("error").at("message"), "disk full");
  EXPECT_EQ(replies[1].at("id"), 2);
  EXPECT_EQ(replies[2].at("id"), 3);
  EXPECT_EQ(replies[2].at("result").at("name"), "imucald");
}

TEST(late_replies, a_call_the_handler_lets_go_of_is_answered_with_an_internal_error) {
  // GIVEN a slow call
  ServerHarness server;
  RawClient client(server.socket_path());
  ASSERT_TRUE(client.send(std::string(kSlowLine) + "\n"));
  ASSERT_TRUE(server.handler().wait_for_slow_calls(1));

  // WHEN the handler drops it without completing it
  server.on_io([&] { server.handler().late_replies.clear(); });

  // THEN the client gets an internal error, and the connection goes on
  const Json reply = client.read_json();
  EXPECT_EQ(reply.at("id"), 1);
  EXPECT_EQ(reply.at("error").at("code"), -32603);
  EXPECT_EQ(client.call(R"({"jsonrpc":"2.0","id":2,"method":"version"})").at("id"), 2);
}

TEST(late_replies, a_reply_for_a_client_that_has_gone_is_dropped) {
  // GIVEN a slow call whose client closes before it completes
  ServerHarness server;
  auto gone = std::make_unique<RawClient>(server.socket_path());
  ASSERT_TRUE(gone->send(std::string(kSlowLine) + "\n"));
  ASSERT_TRUE(server.handler().wait_for_slow_calls(1));
  gone.reset();

  // WHEN the call completes, twice (the second completion does nothing)
  complete_slow_call(server, 0, Json{{"done", true}});
  complete_slow_call(server, 0, Json{{"done", false}});

  // THEN the server goes on serving others
  RawClient other(server.socket_path());
  EXPECT_EQ(other.call(R"({"jsonrpc":"2.0","id":5,"method":"version"})").at("id"), 5);
}

TEST(late_replies, calls_still_waiting_when_the_server_closes_are_dropped_with_it) {
  // GIVEN slow calls of two clients, one of them in a batch
  auto server = std::make_unique<ServerHarness>();
  RawClient single(server->socket_path());
  RawClient batch(server->socket_path());
  ASSERT_TRUE(single.send(std::string(kSlowLine) + "\n"));
  ASSERT_TRUE(batch.send("[" + std::string(kSlowLine) + "]\n"));
  ASSERT_TRUE(server->handler().wait_for_slow_calls(2));

  // WHEN the server closes with them unanswered (the handler lets go of them after it)
  server.reset();

  // THEN both clients see the end of the connection without a reply
  EXPECT_FALSE(single.read_line().has_value());
  EXPECT_TRUE(single.closed_by_peer(0));
  EXPECT_FALSE(batch.read_line().has_value());
  EXPECT_TRUE(batch.closed_by_peer(0));
}
