#include "core/contact_history_store.h"

#include <gtest/gtest.h>

#include <vector>

using pkddem::ContactHistoryStore;

TEST(ContactHistoryStore, AddFindAndClear)
{
  ContactHistoryStore store(3);
  store.resize(4);
  const double a[3] = {1, 2, 3}, b[3] = {-4, 5, 6.5};
  store.add(2, 17, a);
  store.add(2, 9007199254740991LL, b);    // largest ID a double holds exactly
  ASSERT_EQ(store.count(2), 2);
  ASSERT_NE(store.find(2, 17), nullptr);
  EXPECT_EQ(store.find(2, 17)[2], 3.0);
  EXPECT_EQ(store.find(2, 9007199254740991LL)[0], -4.0);
  EXPECT_EQ(store.find(2, 18), nullptr);
  EXPECT_EQ(store.find(1, 17), nullptr);
  store.clear(2);
  EXPECT_EQ(store.count(2), 0);
}

TEST(ContactHistoryStore, PackUnpackRoundTripAndCopy)
{
  ContactHistoryStore store(2);
  store.resize(3);
  const double a[2] = {0.25, -1e-300}, b[2] = {7, 8};
  store.add(0, 5, a);
  store.add(0, 6, b);
  std::vector<double> buf(store.packed_size(0));
  EXPECT_EQ(store.pack(0, buf.data()), 1 + 2 * 3);
  EXPECT_EQ(store.unpack(2, buf.data()), 1 + 2 * 3);
  EXPECT_EQ(store.find(2, 5)[1], -1e-300);
  EXPECT_EQ(store.find(2, 6)[0], 7.0);
  store.copy(2, 1);
  EXPECT_EQ(store.count(1), 2);
  EXPECT_EQ(store.max_packed_size(3), 7);
  store.clear(0);
  store.clear(1);
  store.clear(2);
  EXPECT_EQ(store.max_packed_size(3), 1);
}
