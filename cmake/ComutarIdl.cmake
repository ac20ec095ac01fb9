# comutar_generate_idl(<target> ROOTS <dirs...> IDL <files...> [TYPEOBJECT] [LINK <targets...>])
#
# Runs fastddsgen at build time into the build tree (nothing generated is committed) and
# builds the result as a static, position-independent library <target>. Each IDL file is named
# by its path under one of ROOTS, as ROS 2 lays packages out (`comutar/msg/RobotPose.idl`,
# `sensor_msgs/msg/LaserScan.idl`), and its generated code lands in the same folder under
# `generated/` (`#include "sensor_msgs/msg/LaserScanPubSubTypes.h"`), which is where the code
# fastddsgen writes for an including file looks for it.
#
# fastddsgen writes every output into one flat folder, and also regenerates every IDL a file
# includes, so all files go through one command owned by exactly one target (two commands
# writing the same outputs race in parallel builds) into a staging folder, and are then copied
# into their package folders; base names must therefore be unique across packages.
# -typeros2 puts ROS 2's names on the wire (sensor_msgs::msg::dds_::LaserScan_) while the C++
# keeps the IDL's. TYPEOBJECT adds -typeobject: each type's TypeObject registered locally, which
# Fast DDS's SQL content filters need (the bindings keep it out of discovery with
# auto_fill_type_information(false), because Cyclone DDS 0.10 rejects that parameter); it is a
# third, large source per file, so only the types a filter may look at have it. LINK: the
# targets holding the types these files include (another comutar_generate_idl's).
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(comutar_generate_idl target)
  cmake_parse_arguments(GEN "TYPEOBJECT" "" "ROOTS;IDL;LINK" ${ARGN})
  set(staging "${CMAKE_CURRENT_BINARY_DIR}/generated-staging-${target}")
  set(kinds .cxx PubSubTypes.cxx)
  set(header_kinds .h PubSubTypes.h)
  set(typeobject)
  if(GEN_TYPEOBJECT)
    list(APPEND kinds TypeObject.cxx)
    list(APPEND header_kinds TypeObject.h)
    set(typeobject -typeobject)
  endif()
  set(outroot "${CMAKE_CURRENT_BINARY_DIR}/generated")
  set(sources)
  set(headers)
  set(inputs)
  set(includes)
  set(copies)
  set(seen)
  foreach(root IN LISTS GEN_ROOTS)
    get_filename_component(abs_root "${root}" ABSOLUTE)
    list(APPEND includes -I "${abs_root}")
  endforeach()
  foreach(idl IN LISTS GEN_IDL)
    get_filename_component(base "${idl}" NAME_WE)
    get_filename_component(dir "${idl}" DIRECTORY)
    if(base IN_LIST seen)
      message(FATAL_ERROR "comutar_generate_idl: two IDL files are named ${base}: fastddsgen's outputs would collide")
    endif()
    list(APPEND seen "${base}")
    set(abs "")
    foreach(root IN LISTS GEN_ROOTS)
      get_filename_component(candidate "${root}/${idl}" ABSOLUTE)
      if(abs STREQUAL "" AND EXISTS "${candidate}")
        set(abs "${candidate}")
      endif()
    endforeach()
    if(abs STREQUAL "")
      message(FATAL_ERROR "comutar_generate_idl: ${idl} is under none of ${GEN_ROOTS}")
    endif()
    list(APPEND inputs "${abs}")
    set(staged)
    foreach(suffix IN LISTS kinds)
      list(APPEND sources "${outroot}/${dir}/${base}${suffix}")
      list(APPEND staged "${staging}/${base}${suffix}")
    endforeach()
    foreach(suffix IN LISTS header_kinds)
      list(APPEND headers "${outroot}/${dir}/${base}${suffix}")
      list(APPEND staged "${staging}/${base}${suffix}")
    endforeach()
    list(APPEND copies COMMAND ${CMAKE_COMMAND} -E make_directory "${outroot}/${dir}"
                       COMMAND ${CMAKE_COMMAND} -E copy ${staged} "${outroot}/${dir}/")
  endforeach()
  add_custom_command(
    OUTPUT ${sources} ${headers}
    COMMAND ${CMAKE_COMMAND} -E rm -rf "${staging}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${staging}"
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -typeros2 ${typeobject} ${includes} -d "${staging}" ${inputs}
    ${copies}
    DEPENDS ${inputs}
    COMMENT "fastddsgen: generating type support for ${target}"
    VERBATIM)
  add_library(${target} STATIC ${sources} ${headers})
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${outroot}>")
  target_link_libraries(${target} PUBLIC ${GEN_LINK} fastcdr fastrtps)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
