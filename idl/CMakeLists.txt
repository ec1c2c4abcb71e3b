# The wire types: fastddsgen runs at build time into the build tree (like Cyclone's idlc_generate);
# nothing generated is committed. Only bus/dds links this library.
find_program(FASTDDSGEN fastddsgen REQUIRED)

# pursuit_idl_generate(<target> <file.idl>): a static library of the generated C++ for one IDL file.
function(pursuit_idl_generate target idl)
  get_filename_component(name ${idl} NAME_WE)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(files ${out}/${name}.cxx ${out}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${files} ${out}/${name}.h ${out}/${name}PubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out} ${out}/tmp
    # -t: its preprocessed copy of the IDL goes to the build tree, not /tmp (left there every build)
    COMMAND ${FASTDDSGEN} -replace -t ${out}/tmp -d ${out} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  add_library(${target} STATIC ${files})
  target_include_directories(${target} SYSTEM PUBLIC ${out})
  target_link_libraries(${target} PUBLIC fastrtps fastcdr)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

pursuit_idl_generate(pursuit_idl ${CMAKE_CURRENT_SOURCE_DIR}/pursuit.idl)
