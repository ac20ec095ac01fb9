add_subdirectory(plugins)
# The ThreadSanitizer job's control: a race it must report (cmake/dev.sh, test/tsan).
if(COMUTAR_TSAN)
  add_executable(tsan_race_probe tsan/race_probe.cpp)
endif()

# Unit tests live beside the modules they test (core/src/<module>/*_test.cpp, sim/src/).
set(core_src ${PROJECT_SOURCE_DIR}/core/src)
comutar_add_test(unit_tests LABEL unit SOURCES
  ${core_src}/model/resource_test.cpp
  ${core_src}/model/resource_ledger_test.cpp
  ${core_src}/model/action_test.cpp
  ${core_src}/model/query_test.cpp
  ${core_src}/model/names_test.cpp
  ${core_src}/model/response_time_test.cpp
  ${core_src}/model/lists_test.cpp
  ${core_src}/model/input_file_test.cpp
  ${core_src}/manifest/manifest_test.cpp
  ${core_src}/dataplane/sensor_database_test.cpp
  ${core_src}/dataplane/connection_qos_test.cpp
  ${core_src}/dataplane/provenance_test.cpp
  ${core_src}/feasibility/position_feasibility_test.cpp
  ${core_src}/dds/messages_test.cpp
  LIBRARIES comutar_msgs)

# Real certificates and signed documents, checked with OpenSSL.
comutar_add_test(security_tests LABEL unit SOURCES ${core_src}/security/security_test.cpp LIBRARIES OpenSSL::Crypto)

comutar_add_test(task_supervisor_tests LABEL unit SOURCES ${core_src}/allocation/task_supervisor_test.cpp)
add_dependencies(task_supervisor_tests comutar_test_plugins)

comutar_add_test(dispatch_tests LABEL unit SOURCES ${core_src}/dispatch/task_store_test.cpp LIBRARIES SQLite::SQLite3)

# The HTTP API and the dashboard's streams through real HTTP clients, on domains 70 to 75.
comutar_add_test(http_dashboard_tests LABEL integration SOURCES ${core_src}/dispatch/http_dashboard_test.cpp
                 LIBRARIES PkgConfig::HTTPLIB)
add_dependencies(http_dashboard_tests comutar_test_plugins)

# Forks a participant and kills it: a binary of its own.
comutar_add_test(shm_cleaner_tests LABEL unit SOURCES ${core_src}/dds/shm_cleaner_test.cpp LIBRARIES fastrtps fastcdr)

# A loaded default profile stays in the process: these have a binary of their own.
comutar_add_test(dds_profile_tests LABEL unit SOURCES ${core_src}/dds/profiles_test.cpp)

comutar_add_test(sim_tests LABEL unit SOURCES ${PROJECT_SOURCE_DIR}/sim/src/simulator_test.cpp LIBRARIES comutar_sim)

comutar_add_test(integration_tests LABEL integration SOURCES
  integration/plugin_loader_test.cpp
  integration/robot_test.cpp
  integration/cli_test.cpp)
target_compile_definitions(integration_tests PRIVATE COMUTAR_TEST_VERSION="${PROJECT_VERSION}")
comutar_add_test(auction_tests LABEL integration SOURCES integration/auction_test.cpp LIBRARIES comutar_sim)
add_dependencies(auction_tests comutar_test_plugins comutar_read_laser comutar_localize comutar_detect_box
  comutar_push_box comutar_export_data comutar_import_data)
comutar_add_test(auction_dds_tests LABEL integration SOURCES integration/auction_dds_test.cpp)
add_dependencies(auction_dds_tests comutar_test_plugins comutar_localize)
comutar_add_test(fleet_dds_tests LABEL integration SOURCES integration/fleet_dds_test.cpp)
add_dependencies(fleet_dds_tests comutar_test_plugins)
comutar_add_test(coordination_dds_tests LABEL integration SOURCES integration/coordination_dds_test.cpp)
add_dependencies(coordination_dds_tests comutar_test_plugins comutar_relay_data)
# Bare Fast DDS peers against a data plane: a hostile participant's raw bytes under a framework
# type (domain 88); an auctioneer whose bid reader is matched late (domains 82, 83).
comutar_add_test(hostile_dds_tests LABEL integration SOURCES ${core_src}/dds/hostile_test.cpp
                 ${core_src}/dds/reply_wait_test.cpp LIBRARIES comutar_msgs fastrtps fastcdr)
# DDS Security with real certificates; domains 150 to 159.
comutar_add_test(security_dds_tests LABEL integration SOURCES integration/security_dds_test.cpp)
comutar_add_test(data_plane_tests LABEL integration SOURCES
  integration/data_plane_test.cpp
  integration/query_service_test.cpp)

add_dependencies(integration_tests comutar_test_plugins comutar
  comutar_read_laser comutar_localize comutar_detect_obstacle comutar_avoid_obstacle)
target_compile_definitions(integration_tests PRIVATE COMUTAR_CLI="$<TARGET_FILE:comutar>")

# Example manifests against the JSON Schemas in docs/schemas (python3-jsonschema from Debian).
find_program(SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SYSTEM_PYTHON3)
  find_program(SYSTEM_PYTHON3 python3 REQUIRED)
endif()
add_test(NAME manifest_schemas
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schemas.py ${PROJECT_SOURCE_DIR})
set_tests_properties(manifest_schemas PROPERTIES LABELS unit)

# The house rules: module directions, third-party walls, function and file sizes (pmccabe).
add_test(NAME layout
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py ${PROJECT_SOURCE_DIR}
          ${PROJECT_BINARY_DIR}/comutar_modules.txt)
add_test(NAME layout_check_catches_violations
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout_selftest.py
          ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layout.py)
set_tests_properties(layout layout_check_catches_violations PROPERTIES LABELS unit)

# A plugin built outside the source tree against the installed package, loaded from a manifest.
add_test(NAME external_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/external_plugin.sh
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(external_plugin PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL ON)
if(COMUTAR_BUILD_INTEROP_TESTS)
  add_subdirectory(interop)
endif()

# The distributed mode: two robot processes on one DDS domain.
add_test(NAME distributed_two_robots
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/distributed.sh $<TARGET_FILE:comutar>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/distributed 230)
set_tests_properties(distributed_two_robots PROPERTIES LABELS "integration;dds" TIMEOUT 60)
# The simulator as its own process: two bridged robots push the box over DDS.
add_test(NAME sim_bridge_box_push
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/sim_bridge.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push 231)
set_tests_properties(sim_bridge_box_push PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# Fig. 4 and Fig. 6 across processes: the auction over DDS forms export_data -> import_data.
add_test(NAME box_push_distributed_fig4
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/box_push_distributed.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push 229 fig4)
add_test(NAME box_push_distributed_fault
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/box_push_distributed.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push 224 fault)
set_tests_properties(box_push_distributed_fig4 box_push_distributed_fault PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# Many robots in one process on one participant (`comutar fleet`), beside a robot of its own.
add_test(NAME fleet
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fleet.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 81)
set_tests_properties(fleet PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# `comutar sim --processes --robots-per-process 2`: two robots of one process form a coalition
# and push the box; that process killed is started again; under DDS Security (about 100 s).
add_test(NAME fleet_processes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fleet_processes.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push ${PROJECT_SOURCE_DIR}/scenarios/transport_survey
          ${PROJECT_SOURCE_DIR}/scenarios/nearest 69)
set_tests_properties(fleet_processes PROPERTIES LABELS "integration;dds" TIMEOUT 240)
# The command-line auctioneer against a robot process.
add_test(NAME cli_announce
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/announce.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 223)
set_tests_properties(cli_announce PROPERTIES LABELS "integration;dds" TIMEOUT 60)
# The task service: bad input, a dispatcher killed and restarted on its store, a cancel (about 40 s).
add_test(NAME dispatcher
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dispatcher.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 225)
set_tests_properties(dispatcher PROPERTIES LABELS "integration;dds" TIMEOUT 150)
# The task service's HTTP API and 100 tasks back to back (about 30 s).
add_test(NAME dispatcher_http
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dispatcher_http.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/quick ${PROJECT_BINARY_DIR}/test/plugins 216)
set_tests_properties(dispatcher_http PROPERTIES LABELS "integration;dds" TIMEOUT 180)

# The dashboard in a real browser (Debian's chromium, chromedriver, python3-selenium): two robot
# processes, a task submitted from the page completes, another is cancelled; screenshots at
# 1280x800 and 400x800 in test/artefacts/. Domain 76.
add_test(NAME dashboard_browser
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard_browser.py $<TARGET_FILE:comutar>
          ${CMAKE_CURRENT_SOURCE_DIR}/data/dashboard/scenario.json 76 ${CMAKE_CURRENT_BINARY_DIR}/artefacts)
set_tests_properties(dashboard_browser PROPERTIES LABELS "integration;dds;web" TIMEOUT 300)
# What the dashboard's snapshot shows of Fig. 4 across processes: the box seen live, the left
# robot's import fed by the right one's export, the two-robot coalition, footprints. Domain 77.
add_test(NAME dashboard_fig4
  COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web/dashboard_fig4.py $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push/fig4.json 77)
set_tests_properties(dashboard_fig4 PROPERTIES LABELS "integration;dds;web" TIMEOUT 150)
# A hot standby dispatcher takes over from a killed one (about 30 s).
add_test(NAME dispatcher_standby
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dispatcher_standby.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/quick ${PROJECT_BINARY_DIR}/test/plugins 214)
set_tests_properties(dispatcher_standby PROPERTIES LABELS "integration;dds" TIMEOUT 180)
# Bids know where each robot is, embedded and across processes (about 5 s).
add_test(NAME bids_see_the_pose
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/nearest.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/nearest 215)
set_tests_properties(bids_see_the_pose PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# A robot parked by its own constraints says so, embedded and across processes (about 6 s).
add_test(NAME a_parked_robot_says_so
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/parked.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/parked 213)
set_tests_properties(a_parked_robot_says_so PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# A plugin that crashes, exits or hangs in step(): said, contained, its task moved (about 20 s).
add_test(NAME plugin_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/plugin_faults.sh $<TARGET_FILE:comutar>
          ${PROJECT_BINARY_DIR}/test/plugins ${CMAKE_CURRENT_SOURCE_DIR}/data/faulty 205)
set_tests_properties(plugin_faults PROPERTIES LABELS "integration;dds;faults" TIMEOUT 240)
# fuzz_messages' seeds (test/fuzz/corpus/messages) are what make_seeds writes from the IDL today.
add_executable(make_seeds fuzz/make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE comutar_msgs comutar_ros2_msgs fastrtps fastcdr)
comutar_set_warnings(make_seeds)
add_test(NAME fuzz_seeds_current
  COMMAND bash -c "d=$(mktemp -d) && $<TARGET_FILE:make_seeds> $d && diff -r $d ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/messages && rm -rf $d || { echo 'the seeds of test/fuzz/corpus/messages are stale: run make_seeds test/fuzz/corpus/messages'; exit 1; }")
set_tests_properties(fuzz_seeds_current PROPERTIES LABELS "unit")
# Discovery through the Fast DDS Discovery Server, as ROS 2 users set it (about 10 s).
add_test(NAME discovery_server
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/discovery_server.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 212 21812)
set_tests_properties(discovery_server PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# The install tree, pkg-config and the Debian package (about 40 s).
add_test(NAME install_and_package
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/install.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_and_package PROPERTIES LABELS "integration;dds" TIMEOUT 300 RUN_SERIAL TRUE)
# A robot process the simulator started is killed: reported with its signal, its task moves on.
add_test(NAME spawned_robot_dies
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/spawned_robot_dies.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 209)
set_tests_properties(spawned_robot_dies PROPERTIES LABELS "integration;dds" TIMEOUT 150)
# A robot paused past its lease leaves the market and comes back when resumed (about 10 s).
add_test(NAME presence_heals
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/presence_heals.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/quick ${PROJECT_BINARY_DIR}/test/plugins 220)
set_tests_properties(presence_heals PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# A robot process paused 4 s and resumed goes on (about 35 s).
add_test(NAME paused_robot_resumes
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/paused_robot_resumes.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 221)
set_tests_properties(paused_robot_resumes PROPERTIES LABELS "integration;dds" TIMEOUT 150)
# `comutar sim --processes` stopped by SIGTERM ends cleanly (about 10 s).
add_test(NAME sim_interrupted
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/sim_interrupted.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 232)
set_tests_properties(sim_interrupted PROPERTIES LABELS "integration;dds" TIMEOUT 90)
# Robots that come and go, one process per robot (about 25 s).
add_test(NAME distributed_come_and_go
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/come_and_go_distributed.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 218)
set_tests_properties(distributed_come_and_go PROPERTIES LABELS "integration;dds" TIMEOUT 120)
# Fig. 9 (a), (b), (c) one process per robot, from the one command; about 100 s.
add_test(NAME distributed_fig9
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fig9_distributed.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 219)
set_tests_properties(distributed_fig9 PROPERTIES LABELS "integration;dds;slow" TIMEOUT 400)
# Missions under packet loss (issue #16): an experiment one process per robot over UDP only, in a
# network namespace that drops that share of the datagrams (test/faults/; skipped, code 77, when
# not root). Fig. 4 at 10 % in the default run (about 20 s); the rest of the matrix is `slow`.
add_test(NAME loss_fig4_10
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/lossy_mission.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/box_push/fig4.json 10 217)
set_tests_properties(loss_fig4_10 PROPERTIES LABELS "integration;dds;faults" TIMEOUT 150 SKIP_RETURN_CODE 77)
# The slow part of the loss matrix (docs/faults.md): each in a namespace of its own.
foreach(row IN ITEMS "box_push/fig4.json;30;fig4_30" "transport_survey/run_b.json;30;fig9b_30"
                     "transport_survey/come_and_go.json;20;come_and_go_20" "box_push/fault.json;20;fig6_20")
  list(GET row 0 scenario)
  list(GET row 1 loss)
  list(GET row 2 name)
  add_test(NAME loss_${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/lossy_mission.sh $<TARGET_FILE:comutar>
            ${PROJECT_SOURCE_DIR}/scenarios/${scenario} ${loss} 217 --speed 4)
  set_tests_properties(loss_${name} PROPERTIES LABELS "integration;dds;faults;slow" TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()
# A holder SIGKILLed mid-task at 20 % loss: its task goes to the other robot (about 35 s).
add_test(NAME kill_under_loss_20
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/kill_under_loss.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 20 217)
set_tests_properties(kill_under_loss_20 PROPERTIES LABELS "integration;dds;faults;slow" TIMEOUT 200 SKIP_RETURN_CODE 77)
# Fencing: a holder cut off from the dispatcher only (nftables between their processes, in a
# namespace of its own) holds still before its successor starts, and lets go once the partition
# heals (about 60 s). Without fencing (slow), the same partition has two robots drive the task.
add_test(NAME partition_holder_holds_still
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/partition.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 217)
set_tests_properties(partition_holder_holds_still PROPERTIES LABELS "integration;dds;faults" TIMEOUT 200
                     SKIP_RETURN_CODE 77)
add_test(NAME partition_without_fencing_two_holders
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/partition.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 217 --holder-lease 0)
set_tests_properties(partition_without_fencing_two_holders PROPERTIES LABELS "integration;dds;faults;slow" TIMEOUT 200
                     SKIP_RETURN_CODE 77 ENVIRONMENT "EXPECT_TWO_HOLDERS=1")
# Fencing: the holder of a task paused about 6 s lets it go on resume and does not drive beside
# its successor (about 35 s).
add_test(NAME paused_holder_lets_go
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/paused_holder_lets_go.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 206)
set_tests_properties(paused_holder_lets_go PROPERTIES LABELS "integration;dds;faults" TIMEOUT 150)
# Robots killed and paused at random moments (seeded), three robots, two transports and a
# survey; killed ones are restarted: every task completes, never two running holders (about 60 s).
add_test(NAME holders_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/holders_test.sh)
set_tests_properties(holders_check PROPERTIES LABELS "faults")
add_test(NAME random_faults_seed3
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/random_faults.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 3 207 3 kill,pause)
set_tests_properties(random_faults_seed3 PROPERTIES LABELS "integration;dds;faults" TIMEOUT 240)
# More seeds, more faults, and under 10 % UDP loss (in a namespace of its own): slow.
foreach(row IN ITEMS "11;208;5;0" "12;210;5;0" "22;211;5;0" "14;217;3;10")
  list(GET row 0 seed)
  list(GET row 1 domain)
  list(GET row 2 count)
  list(GET row 3 loss)
  add_test(NAME random_faults_seed${seed}_loss${loss}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/random_faults.sh $<TARGET_FILE:comutar>
            ${PROJECT_SOURCE_DIR}/scenarios/transport_survey ${seed} ${domain} ${count} kill,pause ${loss})
  set_tests_properties(random_faults_seed${seed}_loss${loss} PROPERTIES LABELS "integration;dds;faults;slow"
                       TIMEOUT 400 SKIP_RETURN_CODE 77)
endforeach()
# At 5 % loss in a namespace of its own, four kills and pauses: the holder leases (fencing, on
# by default) lapse only where a holder is really cut off or paused (about 2 min).
add_test(NAME random_faults_seed21_loss5
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/random_faults.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 21 217 4 kill,pause 5)
set_tests_properties(random_faults_seed21_loss5 PROPERTIES LABELS "integration;dds;faults;slow" TIMEOUT 400
                     SKIP_RETURN_CODE 77)
# A run SIGKILLed with everything it started keeps the records it wrote as it went (about 20 s).
add_test(NAME sim_killed_keeps_records
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/sim_killed_keeps_records.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 212)
set_tests_properties(sim_killed_keeps_records PROPERTIES LABELS "integration;dds;faults" TIMEOUT 90)
# A robot blocked by one that does not move: the simulator says whose body (about 10 s).
add_test(NAME blocked_by_a_still_robot
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/blocked_by_a_still_robot.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/blocked 226)
set_tests_properties(blocked_by_a_still_robot PROPERTIES LABELS "integration;dds;faults" TIMEOUT 90)
# The dispatcher waits for the robots it is told to expect before announcing (about 5 s).
add_test(NAME dispatcher_expect
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/dispatcher_expect.sh $<TARGET_FILE:comutar> 227)
set_tests_properties(dispatcher_expect PROPERTIES LABELS "integration;dds" TIMEOUT 60)
# Coordination across processes: a relay's demands on its gateway, admitted by the gateway.
add_test(NAME distributed_coordination
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/coordination.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/admission_demo 222)
set_tests_properties(distributed_coordination PROPERTIES LABELS "integration;dds" TIMEOUT 60)
# A robot process killed mid-task: its task is re-auctioned and completed by another robot.
add_test(NAME distributed_robot_killed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/robot_killed.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey 228)
set_tests_properties(distributed_robot_killed PROPERTIES LABELS "integration;dds" TIMEOUT 150)

comutar_add_test(motion_tests LABEL integration SOURCES integration/motion_test.cpp LIBRARIES comutar_sim)
add_dependencies(motion_tests comutar_test_plugins comutar_read_laser comutar_localize comutar_detect_obstacle
  comutar_avoid_obstacle comutar_transport comutar_survey)
# DDS Security from the command line, with real certificates (issue #17, item 1); with the
# interop tests, a Cyclone DDS peer without credentials too.
set(security_cyclone_peer none)
if(COMUTAR_BUILD_INTEROP_TESTS)
  set(security_cyclone_peer $<TARGET_FILE:cyclone_peer>)
endif()
add_test(NAME security_cli  # domains 78 and 79
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/security_cli.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/test/data/quick ${PROJECT_BINARY_DIR}/test/plugins 78 ${security_cyclone_peer}
          ${PROJECT_SOURCE_DIR}/scenarios/nearest)
set_tests_properties(security_cli PROPERTIES LABELS "integration;dds" TIMEOUT 180)
# Hostile files and numbers (issue #17, item 3): refused with their path, never an abort or a hang.
add_test(NAME bad_inputs_refused
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/bad_inputs.sh $<TARGET_FILE:comutar>
          ${PROJECT_SOURCE_DIR}/scenarios/transport_survey)
set_tests_properties(bad_inputs_refused PROPERTIES LABELS "integration" TIMEOUT 120)
