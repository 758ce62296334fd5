# swarm_idl_generate(OUT_SRCS OUT_DIR idl...): runs fastddsgen -typeros2 at build time
# for each IDL, regenerating when the IDL changes. Generated code is never committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
function(swarm_idl_generate out_srcs out_dir)
  set(srcs)
  file(MAKE_DIRECTORY ${out_dir})
  foreach(idl IN LISTS ARGN)
    get_filename_component(base ${idl} NAME_WE)
    set(gen ${out_dir}/${base}.cxx ${out_dir}/${base}.h
            ${out_dir}/${base}PubSubTypes.cxx ${out_dir}/${base}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${FASTDDSGEN} -typeros2 -replace -d ${out_dir} ${idl}
      DEPENDS ${idl}
      COMMENT "fastddsgen ${base}.idl"
      VERBATIM)
    list(APPEND srcs ${out_dir}/${base}.cxx ${out_dir}/${base}PubSubTypes.cxx)
  endforeach()
  set(${out_srcs} ${srcs} PARENT_SCOPE)
endfunction()
