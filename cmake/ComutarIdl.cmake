# comutar_generate_idl(<target> IDL <files...>)
#
# Runs fastddsgen at build time into the build tree (nothing generated is committed) and
# builds the result as a static, position-independent library <target>. fastddsgen also
# regenerates every IDL a file includes, so all files go through one command owned by
# exactly one target: two commands writing the same outputs race in parallel builds.
# -typeobject registers each type's TypeObject locally, which Fast DDS's SQL content filters
# need; the bindings keep it out of discovery (auto_fill_type_information(false)) because
# Cyclone DDS 0.10 rejects that parameter.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

function(comutar_generate_idl target)
  cmake_parse_arguments(GEN "" "" "IDL" ${ARGN})
  set(outdir "${CMAKE_CURRENT_BINARY_DIR}/generated/comutar/msg")
  set(sources)
  set(headers)
  set(inputs)
  foreach(idl IN LISTS GEN_IDL)
    get_filename_component(base "${idl}" NAME_WE)
    get_filename_component(abs "${idl}" ABSOLUTE)
    list(APPEND inputs "${abs}")
    list(APPEND sources "${outdir}/${base}.cxx" "${outdir}/${base}PubSubTypes.cxx" "${outdir}/${base}TypeObject.cxx")
    list(APPEND headers "${outdir}/${base}.h" "${outdir}/${base}PubSubTypes.h" "${outdir}/${base}TypeObject.h")
  endforeach()
  add_custom_command(
    OUTPUT ${sources} ${headers}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${outdir}"
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -cs -typeros2 -typeobject -I "${CMAKE_CURRENT_SOURCE_DIR}"
            -d "${outdir}" ${inputs}
    DEPENDS ${inputs}
    COMMENT "fastddsgen: generating type support for ${target}"
    VERBATIM)
  add_library(${target} STATIC ${sources} ${headers})
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>")
  target_link_libraries(${target} PUBLIC fastcdr fastrtps)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
