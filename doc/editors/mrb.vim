" mrb.vim -- Vim syntax for mrb model files (*.mrb).
" Install: copy to ~/.vim/syntax/mrb.vim and add to ~/.vim/filetype.vim (or
" ~/.vimrc):   autocmd BufRead,BufNewFile *.mrb setfiletype mrb
" The keyword and function lists are checked against mrb's lexer and its
" function table by tests/editors.sh, so they cannot drift.
if exists("b:current_syntax")
  finish
endif

" statements and items
syn keyword mrbStatement title let gravity analysis body mount load base for if else then include type link
syn keyword mrbStatement joint constraint part
syn keyword mrbItem shape density mass inertia at place orient point connect to stiffness damping rotational
syn keyword mrbItem on force moment loss centre center travel unbalance speed phase about in
syn keyword mrbJoint rigid ball hinge slider
syn keyword mrbOperator and or not
" functions: mathematics, time functions and shock pulses
syn keyword mrbFunction sin cos tan asin acos atan atan2 sqrt abs exp log min max hypot norm dot cross
syn keyword mrbFunction rect step ramp halfsine sine table haversine sawtooth isawtooth trapezoid
syn keyword mrbFunction psd spectrum rayleigh modal axes
syn keyword mrbConstant pi ground
syn match mrbNumber "\<\d\+\(\.\d*\)\=\([eE][-+]\=\d\+\)\=\>"
syn match mrbNumber "\.\d\+\([eE][-+]\=\d\+\)\=\>"
syn region mrbString start=+"+ skip=+\\"+ end=+"+ oneline
syn match mrbComment "#.*$"

hi def link mrbStatement Statement
hi def link mrbItem Type
hi def link mrbJoint Type
hi def link mrbOperator Operator
hi def link mrbFunction Function
hi def link mrbConstant Constant
hi def link mrbNumber Number
hi def link mrbString String
hi def link mrbComment Comment

let b:current_syntax = "mrb"
