//! The decision vector: named variable blocks, the same at every knot, knot-major.

use std::ops::Range;

/// A variable block (an index into the [`Layout`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Block(pub(crate) usize);

#[derive(Clone, Debug)]
struct BlockInfo {
    name: String,
    size: usize,
    offset: usize,
}

/// The layout of the decision vector: `knots` repetitions of the blocks, in the order they were
/// added (`z = [q₀ v₀ a₀ u₀ λ₀ q₁ ...]`, Eq 6 of the thesis, with the blocks a task declares).
#[derive(Clone, Debug)]
pub struct Layout {
    knots: usize,
    blocks: Vec<BlockInfo>,
    stride: usize,
}

impl Layout {
    /// An empty layout over `knots` knots.
    pub fn new(knots: usize) -> Layout {
        Layout {
            knots,
            blocks: Vec::new(),
            stride: 0,
        }
    }
    /// Adds a block of `size` variables per knot.
    pub fn add_block(&mut self, name: &str, size: usize) -> Block {
        self.blocks.push(BlockInfo {
            name: name.to_string(),
            size,
            offset: self.stride,
        });
        self.stride += size;
        Block(self.blocks.len() - 1)
    }
    /// Number of knots.
    pub fn knots(&self) -> usize {
        self.knots
    }
    /// Variables per knot.
    pub fn stride(&self) -> usize {
        self.stride
    }
    /// Total number of variables.
    pub fn num_variables(&self) -> usize {
        self.knots * self.stride
    }
    /// Size of a block.
    pub fn size(&self, b: Block) -> usize {
        self.blocks[b.0].size
    }
    /// Name of a block.
    pub fn name(&self, b: Block) -> &str {
        &self.blocks[b.0].name
    }
    /// The block called `name`.
    pub fn block(&self, name: &str) -> Option<Block> {
        self.blocks.iter().position(|b| b.name == name).map(Block)
    }
    /// All blocks in order.
    pub fn blocks(&self) -> impl Iterator<Item = Block> + '_ {
        (0..self.blocks.len()).map(Block)
    }
    /// Global indices of block `b` at knot `k`.
    pub fn range(&self, k: usize, b: Block) -> Range<usize> {
        let info = &self.blocks[b.0];
        let start = k * self.stride + info.offset;
        start..start + info.size
    }
}
