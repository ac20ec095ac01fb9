// The loader with real .so files: good ones, and each way a plugin can be broken.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>

#include "plugin/plugin_loader.hpp"
#include "test_support.hpp"

namespace comutar {
namespace {

using test::test_plugin_file;

TEST(PluginLoader, LoadsAPluginAndCreatesItsActions) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto info = loader.load(test_plugin_file("test_demands"));
  ASSERT_TRUE(info.ok()) << info.error().message();
  EXPECT_EQ(info->name, "test_demands");
  EXPECT_NE(std::find(info->actions.begin(), info->actions.end(), "bandwidth_demand"), info->actions.end());
  const ActionFactory* f = catalog.find_action("remote_bandwidth_demand");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->manifest.constraints.size(), 2u);
  auto action = catalog.create("bandwidth_demand");
  ASSERT_TRUE(action.ok());
  EXPECT_NE(action->get(), nullptr);
}

TEST(PluginLoader, LoadingTheSameFileTwiceIsANoOp) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(test_plugin_file("test_demands")).ok());
  auto again = loader.load(test_plugin_file("test_demands"));
  ASSERT_TRUE(again.ok()) << again.error().message();
  EXPECT_EQ(loader.loaded().size(), 1u);
}

TEST(PluginLoader, FindsPluginsByNameInSearchPathsAndEnvironment) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto missing = loader.load("test_demands");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code(), ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message().find("COMUTAR_PLUGIN_PATH"), std::string::npos) << missing.error().message();

  ::setenv("COMUTAR_PLUGIN_PATH", ("/nonexistent:" + std::string(COMUTAR_TEST_PLUGIN_DIR)).c_str(), 1);
  auto from_env = loader.load("test_demands");
  ::unsetenv("COMUTAR_PLUGIN_PATH");
  ASSERT_TRUE(from_env.ok()) << from_env.error().message();

  Catalog c2;
  PluginLoader l2(c2);
  l2.add_search_path("/nonexistent");
  l2.add_search_path(COMUTAR_TEST_PLUGIN_DIR);
  EXPECT_TRUE(l2.load("test_custom_kind").ok());
  auto unknown = l2.load("no_such_plugin");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message().find("/nonexistent"), std::string::npos) << "lists where it looked";
}

TEST(PluginLoader, MissingFileIsNotFound) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load("/nonexistent/libnothing.so");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kNotFound);
  EXPECT_NE(r.error().message().find("does not exist"), std::string::npos);
}

TEST(PluginLoader, FileThatIsNotALibraryIsAPluginError) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load(test::source_path("test/data/not_a_plugin.so"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kPluginError);
  EXPECT_NE(r.error().message().find("cannot load plugin"), std::string::npos) << r.error().message();
}

TEST(PluginLoader, LibraryWithoutEntryPoint) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load(test_plugin_file("test_no_entry"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kPluginError);
  EXPECT_NE(r.error().message().find("no entry point 'comutar_plugin_entry'"), std::string::npos) << r.error().message();
}

TEST(PluginLoader, AbiMismatchIsRefusedBeforeRegistration) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load(test_plugin_file("test_abi_mismatch"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kAbiMismatch);
  EXPECT_NE(r.error().message().find("ABI 999"), std::string::npos) << r.error().message();
  EXPECT_EQ(catalog.find_action("from_another_abi"), nullptr);
}

TEST(PluginLoader, PluginThatThrowsDuringRegistrationRegistersNothing) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load(test_plugin_file("test_throws_in_registration"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kPluginError);
  EXPECT_NE(r.error().message().find("registration exploded"), std::string::npos) << r.error().message();
  EXPECT_EQ(catalog.find_action("registered_before_throw"), nullptr) << "all or nothing";
  EXPECT_TRUE(loader.loaded().empty());
  // The loader still works afterwards.
  EXPECT_TRUE(loader.load(test_plugin_file("test_demands")).ok());
}

TEST(PluginLoader, DuplicateActionNamesAcrossPlugins) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(test_plugin_file("test_demands")).ok());
  const std::size_t before = catalog.actions().size();
  auto r = loader.load(test_plugin_file("test_duplicate_action"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kAlreadyExists);
  EXPECT_NE(r.error().message().find("already provided by plugin 'test_demands'"), std::string::npos)
      << r.error().message();
  EXPECT_EQ(catalog.actions().size(), before);
  EXPECT_EQ(catalog.find_action("bandwidth_demand")->plugin, "test_demands") << "the first one stays";
}

TEST(PluginLoader, DuplicateActionNamesWithinAPlugin) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto r = loader.load(test_plugin_file("test_duplicate_within"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kAlreadyExists);
  EXPECT_NE(r.error().message().find("twice"), std::string::npos);
  EXPECT_EQ(catalog.find_action("twice"), nullptr);
}

TEST(PluginLoader, ConstructorThatThrowsIsAPluginError) {
  Catalog catalog;
  PluginLoader loader(catalog);
  ASSERT_TRUE(loader.load(test_plugin_file("test_demands")).ok());
  auto r = catalog.create("throws_in_constructor");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code(), ErrorCode::kPluginError);
  EXPECT_NE(r.error().message().find("boom in constructor"), std::string::npos);
  EXPECT_TRUE(catalog.create("bandwidth_demand").ok()) << "nothing else broken";
}

TEST(PluginLoader, PluginsDefineResourceKindsAndInformationTypes) {
  Catalog catalog;
  PluginLoader loader(catalog);
  auto info = loader.load(test_plugin_file("test_custom_kind"));
  ASSERT_TRUE(info.ok()) << info.error().message();
  EXPECT_EQ(info->resource_kinds, std::vector<std::string>{"radio-channels"});
  EXPECT_NE(catalog.kinds().find("radio-channels"), nullptr);
  EXPECT_TRUE(catalog.types().contains("channel-report"));
}

bool library_loaded(const std::string& path) {
  void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (h == nullptr) return false;
  dlclose(h);
  return true;
}

TEST(PluginLoader, LibraryStaysLoadedWhileItsObjectsLive) {
  const std::string path = test_plugin_file("test_custom_kind");
  std::shared_ptr<Action> action;
  std::shared_ptr<const ResourceKind> kind;
  {
    Catalog catalog;
    PluginLoader loader(catalog);
    ASSERT_TRUE(loader.load(path).ok());
    auto created = catalog.create("use_channel");
    ASSERT_TRUE(created.ok());
    action = *created;
    kind = catalog.kinds().find("radio-channels");
  }
  // Loader and catalog are gone; the objects they made still work.
  ASSERT_TRUE(library_loaded(path));
  EXPECT_EQ(kind->name(), "radio-channels");
  EXPECT_FALSE(kind->capacity_from(std::nullopt).ok());
  action.reset();
  ASSERT_TRUE(library_loaded(path)) << "the kind still holds it";
  kind.reset();
  EXPECT_FALSE(library_loaded(path)) << "unloaded once nothing from it lives";
}

}  // namespace
}  // namespace comutar
