//! Majority-voting filter over per-sample predictions (paper section 3.3;
//! buffer 25 in the paper's figures).
//!
//! The voted label is the most frequent label among the last `buffer`
//! predictions. Ties keep the current voted label when it is among the
//! tied ones, otherwise the tied label predicted most recently wins. Before
//! any prediction the voted label is idle. Allocation free after
//! construction; the offline evaluation and the online recognizer use this
//! same type.

use recording::Label;

/// A majority-voting filter.
#[derive(Debug, Clone)]
pub struct Voter {
    buf: Vec<u8>,
    counts: Vec<u32>,
    pos: usize,
    len: usize,
    current: Label,
}

impl Voter {
    /// A filter over the last `buffer` predictions of `n_classes` classes.
    #[must_use]
    pub fn new(buffer: usize, n_classes: usize) -> Voter {
        Voter {
            buf: vec![0; buffer.max(1)],
            counts: vec![0; n_classes.max(1)],
            pos: 0,
            len: 0,
            current: Label::IDLE,
        }
    }

    /// The current voted label.
    #[must_use]
    pub fn current(&self) -> Label {
        self.current
    }

    /// Adds one prediction and returns the voted label.
    pub fn push(&mut self, l: Label) -> Label {
        let cap = self.buf.len();
        if self.len == cap {
            let old = self.buf[self.pos] as usize;
            self.counts[old] -= 1;
        } else {
            self.len += 1;
        }
        self.buf[self.pos] = l.0;
        self.counts[l.class()] += 1;
        self.pos = (self.pos + 1) % cap;
        let max = *self.counts.iter().max().expect("at least one class");
        if self.counts[self.current.class()] != max {
            // most recent label with the max count
            for back in 1..=self.len {
                let idx = (self.pos + cap - back) % cap;
                let c = self.buf[idx];
                if self.counts[c as usize] == max {
                    self.current = Label(c);
                    break;
                }
            }
        }
        self.current
    }
}

/// Votes over a sequence (`None` entries, samples without a prediction, are
/// skipped and repeat the current voted label).
#[must_use]
pub fn vote_sequence(preds: &[Option<Label>], buffer: usize, n_classes: usize) -> Vec<Label> {
    let mut v = Voter::new(buffer, n_classes);
    preds
        .iter()
        .map(|p| match p {
            Some(l) => v.push(*l),
            None => v.current(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(s: &str) -> Vec<Option<Label>> {
        s.chars()
            .map(|c| match c {
                '.' => None,
                d => Some(Label(d.to_digit(10).unwrap() as u8)),
            })
            .collect()
    }

    #[test]
    fn voting_on_a_known_sequence() {
        // buffer 3
        let out = vote_sequence(&seq("..0010111222"), 3, 3);
        let got: String = out.iter().map(|l| char::from(b'0' + l.0)).collect();
        // step by step:
        // . . -> idle(0); 0 ->0; 0 ->0; 1 ->[0,0,1]=0; 0 ->[0,1,0]=0;
        // 1 ->[1,0,1]=1; 1 ->[0,1,1]=1; 1 -> 1; 2 ->[1,1,2]=1;
        // 2 ->[1,2,2]=2; 2 -> 2
        assert_eq!(got, "000000111122");
    }

    #[test]
    fn single_outliers_are_filtered_with_buffer_25() {
        let mut s = vec![Some(Label(1)); 40];
        s[20] = Some(Label(2));
        s[30] = Some(Label(3));
        let out = vote_sequence(&s, 25, 4);
        assert!(out.iter().all(|&l| l == Label(1)));
    }

    #[test]
    fn ties_keep_the_current_label() {
        // buffer 2: [1,2] tie -> keep 1; then [2,2] -> 2
        let out = vote_sequence(&seq("1122"), 2, 3);
        assert_eq!(out, vec![Label(1), Label(1), Label(1), Label(2)]);
        // tie with current not among the tied: most recent wins
        let out = vote_sequence(&seq("1123"), 2, 4);
        assert_eq!(out[3], Label(3));
    }
}
