# generate_table(<sources_var> DIR <dir> TYPE <C++ type> SUFFIX <suffix> TEMPLATE <file.in>
#                OUTPUT <file.cpp> [WRAP <function>])
# One table (methods, formats, routes) whose rows are the files DIR/NAME.cpp, each defining
# `const TYPE k_NAME_SUFFIX`. Sets <sources_var> to those files and configures TEMPLATE into
# OUTPUT with @DECLARATIONS@ (one extern per row) and @ENTRIES@ (&k_NAME_SUFFIX, or
# WRAP(&k_NAME_SUFFIX)), ordered by file name. A new file is a new row: no list to edit.
function(generate_table sources_var)
  cmake_parse_arguments(T "" "DIR;TYPE;SUFFIX;TEMPLATE;OUTPUT;WRAP" "" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${T_DIR}/*.cpp)
  list(SORT sources)
  set(DECLARATIONS "")
  set(ENTRIES "")
  foreach(source ${sources})
    get_filename_component(stem ${source} NAME_WE)
    string(APPEND DECLARATIONS "extern const ${T_TYPE} k_${stem}_${T_SUFFIX};\n")
    if(T_WRAP)
      string(APPEND ENTRIES "      ${T_WRAP}(&k_${stem}_${T_SUFFIX}),\n")
    else()
      string(APPEND ENTRIES "      &k_${stem}_${T_SUFFIX},\n")
    endif()
  endforeach()
  configure_file(${T_TEMPLATE} ${T_OUTPUT} @ONLY)
  set(${sources_var} ${sources} PARENT_SCOPE)
endfunction()
