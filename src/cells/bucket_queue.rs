//! A monotone priority queue for small integer keys (Dial 1969): Dijkstra
//! with edge weights at most [`SPAN`]` − 1` pops keys in non-decreasing
//! order, and every key waiting lies within [`SPAN`] of the last popped one,
//! so a ring of [`SPAN`] buckets holds them without sorting. Push and pop
//! are O(1); buffers are kept between uses (no allocation once warm).

/// Number of buckets: one more than the largest edge weight allowed.
pub const SPAN: usize = 8;

/// `(key, item)` entries in a ring of buckets, one key per bucket.
#[derive(Clone, Debug, Default)]
pub struct BucketQueue {
    buckets: [Vec<u32>; SPAN],
    /// Smallest key that may still be waiting.
    cur: u32,
    len: usize,
}

impl BucketQueue {
    /// Empties the queue (keeps the buffers).
    pub fn clear(&mut self) {
        for b in &mut self.buckets {
            b.clear();
        }
        (self.len, self.cur) = (0, 0);
    }

    /// True when nothing waits.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Queues `item` with `key`. Keys must not be below the last popped key
    /// nor reach [`SPAN`] above it (checked in debug builds); into an empty
    /// queue any key goes, and a key outside that window moves it.
    #[inline]
    pub fn push(&mut self, key: u32, item: u32) {
        if self.len == 0 && (key < self.cur || key - self.cur >= SPAN as u32) {
            self.cur = key;
        }
        debug_assert!(
            key >= self.cur && ((key - self.cur) as usize) < SPAN,
            "key {key} outside the window at {}",
            self.cur
        );
        self.buckets[key as usize % SPAN].push(item);
        self.len += 1;
    }

    /// The smallest waiting key.
    #[inline]
    pub fn peek_key(&mut self) -> Option<u32> {
        if self.len == 0 {
            return None;
        }
        while self.buckets[self.cur as usize % SPAN].is_empty() {
            self.cur += 1;
        }
        Some(self.cur)
    }

    /// Moves the window to start at `key` when it is ahead, so that keys up
    /// to `key + SPAN − 1` may be pushed. Nothing may wait below `key`
    /// (true when `key` was popped from elsewhere in key order, as when
    /// sorted seeds are merged with the queue).
    #[inline]
    pub fn advance_to(&mut self, key: u32) {
        if self.len == 0 || key > self.cur {
            debug_assert!(self.peek_key().is_none_or(|k| k >= key), "a key below {key} is waiting");
            self.cur = key;
        }
    }

    /// The entry with the smallest key, `(key, item)`.
    #[inline]
    pub fn pop(&mut self) -> Option<(u32, u32)> {
        if self.len == 0 {
            return None;
        }
        loop {
            if let Some(item) = self.buckets[self.cur as usize % SPAN].pop() {
                self.len -= 1;
                return Some((self.cur, item));
            }
            self.cur += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_like_a_heap_under_dijkstra_use() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut q = BucketQueue::default();
        let mut heap = std::collections::BinaryHeap::new();
        q.push(3, 0);
        heap.push(std::cmp::Reverse(3u32));
        let mut popped = 0;
        while let Some((k, _)) = q.pop() {
            let std::cmp::Reverse(h) = heap.pop().expect("same length");
            assert_eq!(k, h);
            popped += 1;
            // Like a relaxation: new keys within SPAN − 1 of the one popped.
            if popped < 5000 {
                for _ in 0..rng.random_range(1..3) {
                    let nk = k + rng.random_range(1..SPAN as u32);
                    q.push(nk, popped);
                    heap.push(std::cmp::Reverse(nk));
                }
            }
        }
        assert!(heap.is_empty() && q.is_empty() && popped > 1000, "{popped}");
    }
}
