# Extracts the README's C++ example (the ```cpp block after the line "<!-- readme-example -->")
# for tests/examples/readme_example_test.cpp, which compiles and runs it:
#   cmake -DREADME=README.md -DOUTPUT_DIR=DIR -P extract_readme_example.cmake
# writes DIR/readme_example_includes.inc (the block's #include lines, for the file's top) and
# DIR/readme_example_body.inc (the rest of the block, for a function's body: its #include lines
# blanked, a #line directive first, so that a compile error names README.md and its line). A
# file is only rewritten when its text changes.
if(NOT README OR NOT OUTPUT_DIR)
  message(FATAL_ERROR "extract_readme_example.cmake: set README and OUTPUT_DIR")
endif()
file(READ "${README}" text)
set(marker "<!-- readme-example -->")
string(FIND "${text}" "${marker}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${README}: no line \"${marker}\" before the C++ example's ```cpp block")
endif()
string(SUBSTRING "${text}" ${at} -1 rest)
set(fence "```cpp\n")
string(FIND "${rest}" "${fence}" open)
if(open EQUAL -1)
  message(FATAL_ERROR "${README}: no ```cpp block after \"${marker}\"")
endif()
string(LENGTH "${fence}" fence_length)
math(EXPR begin "${at} + ${open} + ${fence_length}")
string(SUBSTRING "${text}" ${begin} -1 rest)
string(FIND "${rest}" "\n```" close)
if(close EQUAL -1)
  message(FATAL_ERROR "${README}: the ```cpp block after \"${marker}\" is not closed")
endif()
math(EXPR close "${close} + 1")  # the block's last newline
string(SUBSTRING "${rest}" 0 ${close} block)

# The README's line of the block's first line: one more than the newlines before it.
string(SUBSTRING "${text}" 0 ${begin} before)
string(REGEX REPLACE "[^\n]" "" newlines "${before}")
string(LENGTH "${newlines}" line)
math(EXPR line "${line} + 1")

string(REGEX MATCHALL "(^|\n)[ \t]*#[ \t]*include[^\n]*" includes "${block}")
if(NOT includes)
  message(FATAL_ERROR "${README}: the C++ example includes no header")
endif()
list(TRANSFORM includes STRIP)
list(JOIN includes "\n" includes)
string(REGEX REPLACE "(^|\n)[ \t]*#[ \t]*include[^\n]*" "\\1" body "${block}")

set(header "// Generated from ${README} (the ```cpp block after ${marker}) by\n"
           "// tests/examples/extract_readme_example.cmake: edit the README, not this file.\n")
string(CONCAT includes_text ${header} "${includes}\n")
string(CONCAT body_text ${header} "#line ${line} \"${README}\"\n" "${body}")
foreach(part includes body)
  file(WRITE "${OUTPUT_DIR}/readme_example_${part}.inc.new" "${${part}_text}")
  file(COPY_FILE "${OUTPUT_DIR}/readme_example_${part}.inc.new"
       "${OUTPUT_DIR}/readme_example_${part}.inc" ONLY_IF_DIFFERENT)
  file(REMOVE "${OUTPUT_DIR}/readme_example_${part}.inc.new")
endforeach()
