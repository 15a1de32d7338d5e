# Embeds every shaders/*.glsl into a static library as a name -> source table, so the
# binary runs from any directory. Regenerated whenever a shader changes.
function(raymarch_embed_shaders target shader_dir)
  file(GLOB shader_files CONFIGURE_DEPENDS ${shader_dir}/*.glsl)
  set(out_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
  add_custom_command(
    OUTPUT ${out_cpp}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out_cpp} "-DFILES=${shader_files}"
            -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/EmbedShadersScript.cmake
    DEPENDS ${shader_files} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/EmbedShadersScript.cmake
    COMMENT "Embedding shaders"
    VERBATIM)
  add_library(${target} STATIC ${out_cpp})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
endfunction()
