//! The handle tables: fixed slots addressed by `(slot, generation)` handles, lock-free, with a
//! flag per slot that keeps two calls from using one object at once.

use crate::{HRI_MAX_HANDLES, HriStatus};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU32, Ordering};

/// A slot of a handle table: the object, its generation, and whether a call is using it.
struct Slot<T> {
    generation: AtomicU32,
    object: AtomicPtr<T>,
    busy: AtomicBool,
}

/// A fixed table of objects addressed by `(slot, generation)` handles, lock-free.
pub(crate) struct Table<T> {
    slots: [Slot<T>; HRI_MAX_HANDLES],
    /// Set in the handles of this table (keeps a controller's handle from naming an arm).
    tag: u64,
}

/// The bits of a handle that say its table.
const TAGS: u64 = 0xffff << 48;
/// The controllers' table.
pub(crate) const CONTROLLER_TAG: u64 = 0xc7 << 48;
/// The arms' table.
pub(crate) const ARM_TAG: u64 = 0xa7 << 48;
/// The tag of a wrist sensor's pipeline's handle.
pub(crate) const SENSOR_TAG: u64 = 0x5e << 48;
/// The tag of a momentum observer's handle.
pub(crate) const OBSERVER_TAG: u64 = 0x0b << 48;

/// The use of a slot's object by one call; the slot is free again when it drops.
struct InUse<'a>(&'a AtomicBool);

impl Drop for InUse<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

impl<T> Table<T> {
    pub(crate) const fn new(tag: u64) -> Self {
        Self {
            slots: [const {
                Slot {
                    generation: AtomicU32::new(1),
                    object: AtomicPtr::new(std::ptr::null_mut()),
                    busy: AtomicBool::new(false),
                }
            }; HRI_MAX_HANDLES],
            tag,
        }
    }

    /// Keep `object`; its handle.
    pub(crate) fn insert(&self, object: Box<T>) -> Result<u64, HriStatus> {
        let p = Box::into_raw(object);
        for (i, s) in self.slots.iter().enumerate() {
            if s.object
                .compare_exchange(std::ptr::null_mut(), p, Ordering::AcqRel, Ordering::Acquire)
                .is_ok()
            {
                let g = s.generation.load(Ordering::Acquire) as u64;
                return Ok(self.tag | (g << 16) | (i as u64 + 1));
            }
        }
        // SAFETY: `p` came from `Box::into_raw` above and was not stored.
        drop(unsafe { Box::from_raw(p) });
        Err(HriStatus::TooManyHandles)
    }

    fn slot(&self, handle: u64) -> Option<(&Slot<T>, u32)> {
        if handle & TAGS != self.tag {
            return None;
        }
        let i = (handle & 0xffff) as usize;
        let g = ((handle >> 16) & 0xffff_ffff) as u32;
        let s = self.slots.get(i.checked_sub(1)?)?;
        Some((s, g))
    }

    /// `f` on the object of `handle`: `HRI_STATUS_BAD_HANDLE` if it does not live,
    /// `HRI_STATUS_BUSY` if another call is using it (nothing waits).
    pub(crate) fn with(&self, handle: u64, f: impl FnOnce(&mut T) -> HriStatus) -> HriStatus {
        let Some((s, g)) = self.slot(handle) else {
            return HriStatus::BadHandle;
        };
        if s.generation.load(Ordering::Acquire) != g {
            return HriStatus::BadHandle;
        }
        if s.busy
            .compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
            .is_err()
        {
            return HriStatus::Busy;
        }
        let _in_use = InUse(&s.busy);
        // Destroyed between the check and taking the slot: not this handle's object any more.
        if s.generation.load(Ordering::Acquire) != g {
            return HriStatus::BadHandle;
        }
        let p = s.object.load(Ordering::Acquire);
        // SAFETY: a live slot's pointer came from `Box::into_raw`; the busy flag, held until
        // `_in_use` drops, keeps any other call (and `remove`) away from it.
        match unsafe { p.as_mut() } {
            Some(object) => f(object),
            None => HriStatus::BadHandle,
        }
    }

    /// Free the object of `handle`; its handle is refused from now on. Refused with
    /// `HRI_STATUS_BUSY` while a call is using it.
    pub(crate) fn remove(&self, handle: u64) -> HriStatus {
        let Some((s, g)) = self.slot(handle) else {
            return HriStatus::BadHandle;
        };
        if s.busy
            .compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
            .is_err()
        {
            return HriStatus::Busy;
        }
        let _in_use = InUse(&s.busy);
        if s.generation
            .compare_exchange(
                g,
                g.wrapping_add(1).max(1),
                Ordering::AcqRel,
                Ordering::Acquire,
            )
            .is_err()
        {
            return HriStatus::BadHandle;
        }
        let p = s.object.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !p.is_null() {
            // SAFETY: the slot held it from `Box::into_raw`, and it is no longer reachable.
            drop(unsafe { Box::from_raw(p) });
        }
        HriStatus::Ok
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_handle_in_use_is_busy_for_a_second_call_and_cannot_be_destroyed() {
        static T: Table<u32> = Table::new(CONTROLLER_TAG);
        let h = T.insert(Box::new(7)).unwrap();
        let inner = T.with(h, |x| {
            *x += 1;
            // A second call while the first uses the object: refused at once.
            assert_eq!(T.with(h, |_| HriStatus::Ok), HriStatus::Busy);
            assert_eq!(T.remove(h), HriStatus::Busy);
            HriStatus::Ok
        });
        assert_eq!(inner, HriStatus::Ok);
        // Free again once the first call returned.
        assert_eq!(
            T.with(h, |x| if *x == 8 {
                HriStatus::Ok
            } else {
                HriStatus::Panic
            }),
            HriStatus::Ok
        );
        assert_eq!(T.remove(h), HriStatus::Ok);
        assert_eq!(T.with(h, |_| HriStatus::Ok), HriStatus::BadHandle);
        // A panic inside a call frees the slot too (the guard drops while unwinding).
        let h = T.insert(Box::new(1)).unwrap();
        let caught = std::panic::catch_unwind(|| T.with(h, |_| panic!("inside")));
        assert!(caught.is_err());
        assert_eq!(T.with(h, |_| HriStatus::Ok), HriStatus::Ok);
        assert_eq!(T.remove(h), HriStatus::Ok);
    }
}
