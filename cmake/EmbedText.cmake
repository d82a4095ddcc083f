# cmake -DINPUT=file -DOUTPUT=file.cc -DSYMBOL=kName -P EmbedText.cmake
# Writes a C++ source defining `extern const char SYMBOL[]` with the file's
# text (a raw string literal), so the report page's assets ship in the binary.
file(READ ${INPUT} content)
string(FIND "${content}" ")sg_embed\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw string delimiter )sg_embed\"")
endif()
file(WRITE ${OUTPUT}.tmp "// Generated from ${INPUT} by cmake/EmbedText.cmake; do not edit.\nnamespace sceneglue {\nextern const char ${SYMBOL}[];\nconst char ${SYMBOL}[] = R\"sg_embed(${content})sg_embed\";\n}  // namespace sceneglue\n")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
