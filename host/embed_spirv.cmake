# cmake -DINPUT=x.spv -DOUTPUT=x_spv.cpp -DNAME=x -P embed_spirv.cmake
# Writes the SPIR-V words of INPUT as `const std::uint32_t spv_NAME[]` (little-endian words).
file(READ ${INPUT} hex HEX)
string(LENGTH "${hex}" len)
math(EXPR rem "${len} % 8")
if(len EQUAL 0 OR NOT rem EQUAL 0)
  message(FATAL_ERROR "${INPUT}: not a SPIR-V binary (${len} hex digits)")
endif()
math(EXPR words "${len} / 8")
string(REGEX REPLACE "([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])"
       "0x\\4\\3\\2\\1u," body "${hex}")
string(REGEX REPLACE "((0x[0-9a-f]+u,){8})" "\\1\n  " body "${body}")
file(WRITE ${OUTPUT}.tmp
"// Generated from ${NAME}.spv by host/embed_spirv.cmake. Do not edit.
#include <cstddef>
#include <cstdint>
namespace anyrig::vkc {
extern const std::uint32_t spv_${NAME}[];
extern const std::size_t spv_${NAME}_words;
alignas(4) const std::uint32_t spv_${NAME}[] = {
  ${body}
};
const std::size_t spv_${NAME}_words = ${words};
}  // namespace anyrig::vkc
")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
