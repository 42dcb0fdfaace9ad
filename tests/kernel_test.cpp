#include <gtest/gtest.h>
#include "kcontact/kernel/self_check.hpp"
TEST(SelfCheck, Passes) { auto r = kc::run_self_check(); for (auto& f : r.failures) ADD_FAILURE() << f; EXPECT_TRUE(r.ok); }
