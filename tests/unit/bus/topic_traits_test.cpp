// Every hand-written TopicTraits<T>::kHasHeapMembers (common/bus/topics.hpp) against what idlc
// generated for T. A wrong `false` copies DDS-owned pointers into plain values (a leak or a
// double free); a wrong `true` frees what was never allocated.
//
// The generated descriptor's DDS_TOPIC_FIXED_SIZE flag would say it directly, but idlc 0.10
// sets it only for @final types; every topic here is @appendable, so the flag is clear on all
// of them. The test therefore reads the descriptor's serializer program (m_ops), where each
// member is one DDS_OP_ADR instruction with its type: an unbounded string (STR) or a sequence
// (SEQ, BSQ) is a heap member; bounded strings (BST), enums (ENU) and fixed arrays of primitives
// live inline.
// It still checks the flag where it is set: a fixed-size type cannot have heap members.

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "base/result.hpp"
#include "bus/topics.hpp"

namespace ldst::bus {
namespace {

/// Whether the top-level members of a descriptor's op program include a heap member, or an
/// error naming the instruction it does not know (the test must then learn it, not guess).
Result<bool> HasHeapMembers(const std::uint32_t* ops, std::uint32_t nops) {
  for (std::uint32_t i = 0; i < nops * 8;) {  // bounded: nops counts instructions
    const std::uint32_t op = ops[i];
    switch (DDS_OP(op)) {
      case DDS_OP_RTS:
        return false;
      case DDS_OP_DLC:
        i += 1;
        continue;
      case DDS_OP_ADR:
        break;
      default:
        return Status(StatusCode::kInternal,
                      "unknown op " + std::to_string(op) + " at " + std::to_string(i));
    }
    switch (DDS_OP_TYPE(op)) {
      case DDS_OP_VAL_1BY:
      case DDS_OP_VAL_2BY:
      case DDS_OP_VAL_4BY:
      case DDS_OP_VAL_8BY:
      case DDS_OP_VAL_BLN:
        i += 2;  // ADR, offset
        break;
      case DDS_OP_VAL_BST:
        i += 3;  // ADR, offset, bound
        break;
      case DDS_OP_VAL_ENU:  // an enum (ProcessStatus.state): inline, 4 bytes
        i += 3;             // ADR, offset, max
        break;
      case DDS_OP_VAL_STR:
      case DDS_OP_VAL_SEQ:
      case DDS_OP_VAL_BSQ:
        return true;
      case DDS_OP_VAL_ARR:
        switch (DDS_OP_SUBTYPE(op)) {
          case DDS_OP_VAL_1BY:
          case DDS_OP_VAL_2BY:
          case DDS_OP_VAL_4BY:
          case DDS_OP_VAL_8BY:
          case DDS_OP_VAL_BLN:
            i += 3;  // ADR, offset, element count
            break;
          case DDS_OP_VAL_STR:
            return true;
          default:
            return Status(StatusCode::kInternal,
                          "array of subtype " + std::to_string(DDS_OP_SUBTYPE(op)) + " at op " +
                              std::to_string(i) + ": teach this test its layout");
        }
        break;
      default:
        return Status(StatusCode::kInternal, "member type " + std::to_string(DDS_OP_TYPE(op)) +
                                                 " at op " + std::to_string(i) +
                                                 ": teach this test its layout");
    }
  }
  return Status(StatusCode::kInternal, "no DDS_OP_RTS in the op program");
}

Result<bool> HasHeapMembers(const dds_topic_descriptor_t& desc) {
  return HasHeapMembers(desc.m_ops, desc.m_nops);
}

template <BusType T>
void ExpectTraitMatchesDescriptor() {
  const dds_topic_descriptor_t& desc = *TopicTraits<T>::Descriptor();
  SCOPED_TRACE(desc.m_typename);
  const Result<bool> generated = HasHeapMembers(desc);
  ASSERT_TRUE(generated.ok()) << generated.status().ToString();
  EXPECT_EQ(TopicTraits<T>::kHasHeapMembers, *generated)
      << "common/bus/topics.hpp says kHasHeapMembers = " << TopicTraits<T>::kHasHeapMembers
      << " for " << desc.m_typename << ", idlc's op program says " << *generated;
  if ((desc.m_flagset & DDS_TOPIC_FIXED_SIZE) != 0) {
    EXPECT_FALSE(TopicTraits<T>::kHasHeapMembers);
  }
}

TEST(TopicTraits, HeapMembersAgreeWithTheGeneratedDescriptors) {
  ExpectTraitMatchesDescriptor<ldst_PoseSample>();
  ExpectTraitMatchesDescriptor<ldst_RangeSample>();
  ExpectTraitMatchesDescriptor<ldst_Observation>();
  ExpectTraitMatchesDescriptor<ldst_TargetPosition>();
  ExpectTraitMatchesDescriptor<ldst_CalibrationParameters>();
  ExpectTraitMatchesDescriptor<ldst_ReferencePoint>();
  ExpectTraitMatchesDescriptor<ldst_CalibrationRequest>();
  ExpectTraitMatchesDescriptor<ldst_CalibrationReply>();
  ExpectTraitMatchesDescriptor<ldst_ProcessStatus>();
}

TEST(TopicTraits, TheDescriptorReaderFindsEachKindOfMember) {
  // The reader itself must be able to fail: a flat type and each heap kind, by construction.
  EXPECT_FALSE(*HasHeapMembers(ldst_TargetPosition_desc));   // BST, 8BY, ARR of 8BY, 4BY
  EXPECT_FALSE(*HasHeapMembers(ldst_ReferencePoint_desc));   // BLN
  EXPECT_TRUE(*HasHeapMembers(ldst_CalibrationReply_desc));  // STR
  EXPECT_TRUE(*HasHeapMembers(ldst_ProcessStatus_desc));     // ENU, STR, SEQ of a struct
  const std::uint32_t unknown_ops[] = {DDS_OP_DLC, DDS_OP_JEQ, DDS_OP_RTS};
  EXPECT_FALSE(HasHeapMembers(unknown_ops, 3).ok());
}

}  // namespace
}  // namespace ldst::bus
