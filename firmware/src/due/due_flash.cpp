#include "due_flash.h"

#include <Arduino.h>
#include <string.h>

#include "due_dwt.h"

namespace meeso {
namespace due {

namespace {

const uint32_t kBank1PageBytes = IFLASH1_PAGE_SIZE;
const uint32_t kFirstPage = IFLASH1_NB_OF_PAGES - FlashPages::kSlots;  // page numbers within bank 1
const uint32_t kCmdEwp = 0x03;     // erase page and write page
const uint32_t kKey = 0x5A;        // FKEY: the command is only taken with this key
// Longest EWP the datasheet allows for is well under 50 ms; a bound so a
// failing controller cannot hang loop() for ever.
const uint32_t kTimeoutCycles = 50u * 1000u * kCyclesPerUs;

static_assert(FlashPages::kPageBytes == IFLASH1_PAGE_SIZE, "flash page size");

volatile uint32_t* page_address(uint8_t slot) {
  return reinterpret_cast<volatile uint32_t*>(IFLASH1_ADDR + (kFirstPage + slot) * kBank1PageBytes);
}

}  // namespace

bool DueFlashPages::erase_write(uint8_t slot, const uint8_t* page) {
  if (slot >= kSlots) return false;
  // Writes into the page's address range fill the controller's latch buffer
  // (32-bit writes only); the command then erases the page and programs it.
  volatile uint32_t* dst = page_address(slot);
  for (uint32_t w = 0; w < kPageBytes / 4; ++w) {
    uint32_t v;
    memcpy(&v, page + 4 * w, 4);
    dst[w] = v;
  }
  EFC1->EEFC_FCR = EEFC_FCR_FKEY(kKey) | EEFC_FCR_FARG(kFirstPage + slot) | EEFC_FCR_FCMD(kCmdEwp);
  const uint32_t t0 = dwt_cycles();
  uint32_t fsr;
  do {
    fsr = EFC1->EEFC_FSR;
    if (dwt_cycles() - t0 > kTimeoutCycles) return false;
  } while ((fsr & EEFC_FSR_FRDY) == 0);
  return (fsr & (EEFC_FSR_FCMDE | EEFC_FSR_FLOCKE)) == 0;
}

void DueFlashPages::read(uint8_t slot, uint8_t* page) {
  if (slot >= kSlots) return;
  const volatile uint8_t* src = reinterpret_cast<const volatile uint8_t*>(page_address(slot));
  for (uint32_t i = 0; i < kPageBytes; ++i) page[i] = src[i];
}

}  // namespace due
}  // namespace meeso
