//! A fixed-capacity FIFO ring on the stack, for the estimators' sample buffers (no heap).

/// Up to `C` items, oldest first; pushing onto a full ring evicts the oldest.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(bound(
    serialize = "T: serde::Serialize",
    deserialize = "T: serde::Deserialize<'de>"
))]
pub struct Ring<T: Copy, const C: usize> {
    #[serde(with = "serde_big_array::BigArray")]
    buf: [T; C],
    head: usize,
    len: usize,
}

impl<T: Copy, const C: usize> Ring<T, C> {
    /// An empty ring; `fill` only initialises the storage.
    pub const fn new(fill: T) -> Self {
        Self {
            buf: [fill; C],
            head: 0,
            len: 0,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn is_full(&self) -> bool {
        self.len == C
    }

    /// Appends `item`; returns the evicted oldest item if the ring was full.
    pub fn push(&mut self, item: T) -> Option<T> {
        if C == 0 {
            return Some(item);
        }
        let evicted = if self.is_full() { self.pop() } else { None };
        self.buf[(self.head + self.len) % C] = item;
        self.len += 1;
        evicted
    }

    /// Removes and returns the oldest item.
    pub fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        let item = self.buf[self.head];
        self.head = (self.head + 1) % C;
        self.len -= 1;
        Some(item)
    }

    /// The oldest item.
    pub fn front(&self) -> Option<&T> {
        self.get(0)
    }

    /// The `i`-th oldest item.
    pub fn get(&self, i: usize) -> Option<&T> {
        (i < self.len).then(|| &self.buf[(self.head + i) % C])
    }

    /// The `i`-th oldest item, mutably.
    pub fn get_mut(&mut self, i: usize) -> Option<&mut T> {
        (i < self.len).then(|| &mut self.buf[(self.head + i) % C])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifo_with_eviction() {
        let mut r: Ring<u32, 3> = Ring::new(0);
        assert_eq!(r.pop(), None);
        for i in 1..=3 {
            assert_eq!(r.push(i), None);
        }
        assert!(r.is_full());
        assert_eq!(r.push(4), Some(1));
        assert_eq!((r.get(0), r.get(2), r.get(3)), (Some(&2), Some(&4), None));
        *r.get_mut(0).unwrap() = 20;
        assert_eq!(r.pop(), Some(20));
        assert_eq!(r.pop(), Some(3));
        assert_eq!(r.push(5), None);
        assert_eq!((r.pop(), r.pop(), r.pop()), (Some(4), Some(5), None));
        assert!(r.is_empty());
    }
}
