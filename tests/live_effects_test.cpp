#include <gtest/gtest.h>
TEST(LivePlaceholder, X) {}
